add_executable(granmix
  main.cpp
  common.cpp
  predict_command.cpp
  cooling_commands.cpp
  sample_command.cpp
  sampling.cpp
  scan_command.cpp
  fit_command.cpp
  coexist_command.cpp
  analyze_command.cpp
  dsmc_command.cpp)
target_link_libraries(granmix PRIVATE granmix::theory granmix::sim granmix::fitting granmix::workflows CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt tomlplusplus::tomlplusplus)
granmix_set_warnings(granmix)
install(TARGETS granmix RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# MPI (OpenMPI from Debian) is optional: without it `granmix scan` runs on local threads only.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  target_link_libraries(granmix PRIVATE MPI::MPI_C)
  # C API only: keep the deprecated MPI C++ bindings out.
  target_compile_definitions(granmix PRIVATE GRANMIX_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
