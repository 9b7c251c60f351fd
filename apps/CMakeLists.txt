add_executable(granmix
  main.cpp
  common.cpp
  predict_command.cpp
  cooling_commands.cpp
  sample_command.cpp)
target_link_libraries(granmix PRIVATE granmix::theory granmix::sim CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt tomlplusplus::tomlplusplus)
granmix_set_warnings(granmix)
install(TARGETS granmix RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
