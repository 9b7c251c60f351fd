cmake_minimum_required(VERSION 3.25)
project(granmix VERSION 0.1.0
        DESCRIPTION "Kinetic theory of driven binary granular mixtures"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRANMIX_WERROR "Treat compiler warnings as errors" OFF)
option(GRANMIX_BUILD_TESTS "Build the Catch2 tests" ON)
option(GRANMIX_BUILD_BENCH "Build the benchmarks" ON)
option(GRANMIX_BUILD_APPS "Build the granmix command-line tool" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer + float-cast-overflow (which GCC's
# `undefined` leaves out) on everything, stopping at the first report (scripts/test.sh runs
# the fast tests and the fuzzers with it).
option(GRANMIX_SANITIZE "Build with ASan, UBSan and -fsanitize=float-cast-overflow" OFF)
if(GRANMIX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# Every binary (CLI, tests, benchmarks) lands in build/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

include(GNUInstallDirs)
include(cmake/GranmixWarnings.cmake)
include(cmake/GranmixLibrary.cmake)
include(cmake/GitRevision.cmake)

find_package(GSL REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS kinsol cvode nvecserial)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# HDF5 (C API): the H5MD trajectory reader (sim-lite/src/h5md.cpp).
find_package(HDF5 REQUIRED COMPONENTS C)

add_subdirectory(core)
add_subdirectory(theory)
add_subdirectory(sim-lite)
add_subdirectory(fitting)
add_subdirectory(workflows)

option(GRANMIX_BUILD_PYTHON "Build the Python bindings (pybind11)" ON)
if(GRANMIX_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(GRANMIX_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(fmt REQUIRED)
  find_package(tomlplusplus REQUIRED)
  add_subdirectory(apps)
endif()

if(GRANMIX_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(GRANMIX_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  include(Catch)
  add_subdirectory(tests)
endif()

# ---- installation and package config (find_package(granmix)) ----
include(CMakePackageConfigHelpers)
install(EXPORT granmixTargets
        NAMESPACE granmix::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmix)
configure_package_config_file(cmake/granmixConfig.cmake.in
  ${PROJECT_BINARY_DIR}/granmixConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmix)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/granmixConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/granmixConfig.cmake
              ${PROJECT_BINARY_DIR}/granmixConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmix)
