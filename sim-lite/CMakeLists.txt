add_library(granmix_sim
  src/model.cpp
  src/simulation.cpp
  src/initial_states.cpp
  src/observables.cpp
  src/sampler.cpp)
add_library(granmix::sim ALIAS granmix_sim)
set_target_properties(granmix_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME granmix_sim)
target_include_directories(granmix_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(granmix_sim PUBLIC cxx_std_20)
target_compile_options(granmix_sim PRIVATE -fno-math-errno)
granmix_set_warnings(granmix_sim)
install(TARGETS granmix_sim EXPORT granmixTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/granmix DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
