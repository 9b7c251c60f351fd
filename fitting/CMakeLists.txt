find_package(Ceres 2 REQUIRED)
granmix_add_library(fitting
  src/scan_table.cpp
  src/chi_fit.cpp
  src/temperature.cpp
  src/profile_fit.cpp)
# Ceres (and the glog it brings) stays private: glog redefines Catch2's CHECK.
target_link_libraries(granmix_fitting PUBLIC granmix_theory PRIVATE Ceres::ceres GSL::gsl)
