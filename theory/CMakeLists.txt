add_library(granmix_theory
  src/errors.cpp
  src/mixture.cpp
  src/energy_balance.cpp
  src/contact_values.cpp
  src/steady_state.cpp
  src/newton_solver.cpp
  src/gsl_solver.cpp
  src/kinsol_solver.cpp
  src/transient.cpp
  ${GRANMIX_BUILD_INFO_CPP})
add_dependencies(granmix_theory granmix_build_info)
add_library(granmix::theory ALIAS granmix_theory)
set_target_properties(granmix_theory PROPERTIES EXPORT_NAME theory OUTPUT_NAME granmix_theory)
target_include_directories(granmix_theory PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(granmix_theory
  PRIVATE GSL::gsl Eigen3::Eigen SUNDIALS::kinsol SUNDIALS::cvode SUNDIALS::nvecserial)
target_compile_features(granmix_theory PUBLIC cxx_std_20)
# granmix never reads errno from libm: let sqrt compile to one instruction.
target_compile_options(granmix_theory PRIVATE -fno-math-errno)
granmix_set_warnings(granmix_theory)

install(TARGETS granmix_theory EXPORT granmixTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/granmix DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
