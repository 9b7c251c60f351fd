granmix_add_library(sim
  src/model.cpp
  src/simulation.cpp
  src/initial_states.cpp
  src/observables.cpp
  src/sampler.cpp)
