granmix_add_library(sim
  src/model.cpp
  src/simulation.cpp
  src/initial_states.cpp
  src/observables.cpp
  src/sampler.cpp
  src/trajectory.cpp
  src/dsmc.cpp
  src/gsd.cpp)
# GSL: the ziggurat normals of the bath kicks (src/random.hpp).
target_link_libraries(granmix_sim PUBLIC granmix_core PRIVATE GSL::gsl)
