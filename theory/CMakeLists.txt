granmix_add_library(theory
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
  src/sonine.cpp
  src/prediction.cpp)
target_link_libraries(granmix_theory
  PUBLIC granmix_core
  PRIVATE GSL::gsl Eigen3::Eigen SUNDIALS::kinsol SUNDIALS::cvode SUNDIALS::nvecserial)
# The Sonine residual is latency-bound on its square roots; it never reads errno, so let the
# compiler drop the errno branch after each sqrt (bench/README.md, Sonine section).
set_source_files_properties(src/sonine.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
