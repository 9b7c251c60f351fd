granmix_add_library(sim
  src/model.cpp
  src/simulation.cpp
  src/engine/state_io.cpp
  src/engine/vector_pair_scan.cpp
  src/initial_states.cpp
  src/observables.cpp
  src/sampler.cpp
  src/trajectory.cpp
  src/dsmc.cpp
  src/gsd.cpp
  src/h5md.cpp)
# GSL: the ziggurat normals of the bath kicks (src/random.hpp); HDF5: the H5MD reader (src/h5md.cpp).
# Internal headers (engine/, random.hpp, ...) by their path under src/.
target_include_directories(granmix_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(granmix_sim PUBLIC granmix_core PRIVATE GSL::gsl HDF5::HDF5)
