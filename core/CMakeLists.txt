# granmix::core — the ground floor under theory and sim-lite: errors, number
# formatting, version, CSV, atomic files, the mixture / restitution / driving model.
granmix_add_library(core
  src/errors.cpp
  src/files.cpp
  src/csv.cpp
  src/model.cpp
  src/statistics.cpp
  src/termination.cpp
  ${GRANMIX_BUILD_INFO_CPP})
add_dependencies(granmix_core granmix_build_info)
# GSL's FFT: the autocorrelation of long time series (statistics.cpp).
target_link_libraries(granmix_core PRIVATE GSL::gsl)
