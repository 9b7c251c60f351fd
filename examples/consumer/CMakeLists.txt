# A downstream project: uses granmix only through its installed package.
cmake_minimum_required(VERSION 3.25)
project(granmix_consumer LANGUAGES C CXX)
find_package(granmix 0.1 REQUIRED COMPONENTS theory sim fitting)
add_executable(granmix_consumer main.cpp)
target_link_libraries(granmix_consumer PRIVATE granmix::theory granmix::sim granmix::fitting)
