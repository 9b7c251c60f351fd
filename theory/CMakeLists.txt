granmix_add_library(theory
  src/errors.cpp
  src/mixture.cpp
  src/energy_balance.cpp
  src/contact_values.cpp
  src/virial_contact.cpp
  src/coexistence.cpp
  src/steady_state.cpp
  src/newton_solver.cpp
  src/gsl_solver.cpp
  src/kinsol_solver.cpp
  src/transient.cpp
  ${GRANMIX_BUILD_INFO_CPP})
add_dependencies(granmix_theory granmix_build_info)
target_link_libraries(granmix_theory
  PRIVATE GSL::gsl Eigen3::Eigen SUNDIALS::kinsol SUNDIALS::cvode SUNDIALS::nvecserial)
