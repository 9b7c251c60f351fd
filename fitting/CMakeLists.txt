find_package(Ceres 2 REQUIRED)
add_library(granmix_fitting
  src/scan_table.cpp
  src/chi_fit.cpp
  src/temperature.cpp
  src/profile_fit.cpp)
add_library(granmix::fitting ALIAS granmix_fitting)
set_target_properties(granmix_fitting PROPERTIES EXPORT_NAME fitting OUTPUT_NAME granmix_fitting)
target_include_directories(granmix_fitting PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Ceres (and the glog it brings) stays private: glog redefines Catch2's CHECK.
target_link_libraries(granmix_fitting PUBLIC granmix_theory PRIVATE Ceres::ceres)
target_compile_features(granmix_fitting PUBLIC cxx_std_20)
granmix_set_warnings(granmix_fitting)
install(TARGETS granmix_fitting EXPORT granmixTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/granmix DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
