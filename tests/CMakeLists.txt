# Catch2 v2 tests. One file per unit, named after it (theory/src/x.cpp -> theory/x_test.cpp).
add_executable(granmix_core_tests
  core/errors_test.cpp
  core/csv_test.cpp
  core/files_test.cpp
  core/model_test.cpp
  core/statistics_test.cpp)
target_link_libraries(granmix_core_tests PRIVATE granmix::core Catch2::Catch2WithMain)
granmix_set_warnings(granmix_core_tests)
catch_discover_tests(granmix_core_tests TEST_PREFIX "core/" EXTRA_ARGS --warn NoTests)

add_executable(granmix_theory_tests
  theory/mixture_test.cpp
  theory/energy_balance_test.cpp
  theory/contact_values_test.cpp
  theory/virial_contact_test.cpp
  theory/chi_reference_test.cpp
  theory/coexistence_test.cpp
  theory/steady_state_test.cpp
  theory/transient_test.cpp
  theory/sonine_test.cpp)
target_link_libraries(granmix_theory_tests PRIVATE granmix::theory Catch2::Catch2WithMain GSL::gsl)
target_compile_definitions(granmix_theory_tests PRIVATE GRANMIX_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
granmix_set_warnings(granmix_theory_tests)
catch_discover_tests(granmix_theory_tests TEST_PREFIX "theory/" EXTRA_ARGS --warn NoTests)

if(GRANMIX_BUILD_APPS)
  # granmix_cli_test(NAME SCRIPT [TIMEOUT s]): tests/cli/SCRIPT.sh run on the built CLI as cli/NAME.
  function(granmix_cli_test name script)
    cmake_parse_arguments(ARG "" "TIMEOUT" "" ${ARGN})
    add_test(NAME cli/${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${script}.sh $<TARGET_FILE:granmix>)
    set_tests_properties(cli/${name} PROPERTIES SKIP_RETURN_CODE 77)  # a tool the test needs is missing
    if(ARG_TIMEOUT)
      set_tests_properties(cli/${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
    endif()
  endfunction()
  add_test(NAME cli/predict_errors
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/predict_cli_test.sh $<TARGET_FILE:granmix>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data)
  granmix_cli_test(scan_resume_failures_mpi scan_cli_test TIMEOUT 600)
  granmix_cli_test(fit_end_to_end_and_bad_tables fit_cli_test TIMEOUT 600)
  granmix_cli_test(coexist_equilibrium_and_single_phases coexist_cli_test TIMEOUT 900)
  granmix_cli_test(coexist_hot_crystal_lever_rule coexist_physics_test TIMEOUT 1800)
  granmix_cli_test(sample_errors_and_outputs sample_cli_test)
  granmix_cli_test(smoke_test_caps_and_finished_resume run_caps_test)
  granmix_cli_test(progress_on_a_terminal progress_test)
  granmix_cli_test(chi_tables_carry_their_model table_model_cli_test)
  granmix_cli_test(output_and_input_safety output_and_input_safety_test)
  granmix_cli_test(every_flag_bad_numbers every_flag_bad_numbers_test)
  granmix_cli_test(fit_temperature_chi_model fit_chi_model_test)
  granmix_cli_test(trajectory_output trajectory_test)
  granmix_cli_test(analyze_trajectories analyze_test)
  granmix_cli_test(analyze_collision_route_from_frames analyze_collision_route_test)
  granmix_cli_test(analyze_profiles_and_pair_distributions analyze_profiles_rdf_test)
  granmix_cli_test(coexist_trajectory_per_replica coexist_trajectory_test)
  granmix_cli_test(analyze_pressure_from_the_file analyze_pressure_test)
  granmix_cli_test(signals_end_runs_cleanly signal_test)
  granmix_cli_test(kill_9_at_20_moments_resumes_bit_identical kill_resume_test TIMEOUT 600)
  granmix_cli_test(target_error_stopping_rule target_error_test)
  granmix_cli_test(full_disk_keeps_checkpoint_and_outputs full_disk_test)
  set_tests_properties(cli/full_disk_keeps_checkpoint_and_outputs PROPERTIES SKIP_RETURN_CODE 77)
  granmix_cli_test(print_config_templates print_config_test)
  granmix_cli_test(dsmc_and_sonine dsmc_test)
  granmix_cli_test(gsd_trajectories gsd_test)
  granmix_cli_test(four_formats_one_analysis formats_test TIMEOUT 900)
  add_test(NAME cli/fuzz_every_text_input
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fuzz_inputs_test.sh $<TARGET_FILE:granmix>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set_tests_properties(cli/fuzz_every_text_input PROPERTIES TIMEOUT 900)
  add_test(NAME cli/result_formats_json_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/result_formats_test.sh $<TARGET_FILE:granmix>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data)
  add_test(NAME cli/error_budget_one_row
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/error_budget_test.sh $<TARGET_FILE:granmix>
                   ${PROJECT_SOURCE_DIR}/scripts/error_budget.py)
  # Every sh line of README.md and docs/*.md, as written (smoke-test caps GRANMIX_MAX_N/_TIME).
  add_test(NAME docs/every_example_runs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/examples_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs/every_example_runs PROPERTIES TIMEOUT 1200)
endif()

# pip install --no-build-isolation . into a fresh venv, import, and the README's Python snippet.
if(GRANMIX_BUILD_PYTHON)
  add_test(NAME package/pip_install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/pip_install_test.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/pip-build)
  set_tests_properties(package/pip_install PROPERTIES TIMEOUT 1200)
endif()

# Builds tests/package/consumer against an install of this tree into a temporary prefix.
add_test(NAME package/find_package_consumer
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_DIR=${PROJECT_SOURCE_DIR}/examples/consumer
                 -DPYTHON=${Python3_EXECUTABLE}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package-work
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
set_tests_properties(package/find_package_consumer PROPERTIES TIMEOUT 600)

# sim-lite tests (the dilute-limit test also links theory: the sampler judges the theory).
add_executable(granmix_sim_tests
  sim/simulation_test.cpp
  sim/initial_states_test.cpp
  sim/observables_test.cpp
  sim/sampler_test.cpp
  sim/event_calendar_test.cpp
  sim/records_test.cpp
  sim/vector_pair_scan_test.cpp
  sim/random_test.cpp
  sim/trajectory_test.cpp
  sim/dsmc_test.cpp)
target_link_libraries(granmix_sim_tests PRIVATE granmix::sim granmix::theory GSL::gsl Catch2::Catch2WithMain)
target_include_directories(granmix_sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim-lite/src)
granmix_set_warnings(granmix_sim_tests)
catch_discover_tests(granmix_sim_tests TEST_PREFIX "sim/" EXTRA_ARGS --warn NoTests)

# fitting tests: the test files never include Ceres or glog (glog redefines CHECK).
add_executable(granmix_fitting_tests
  fitting/scan_table_test.cpp
  fitting/chi_fit_test.cpp
  fitting/temperature_test.cpp
  fitting/profile_fit_test.cpp)
target_link_libraries(granmix_fitting_tests PRIVATE granmix::fitting Catch2::Catch2WithMain)
granmix_set_warnings(granmix_fitting_tests)
catch_discover_tests(granmix_fitting_tests TEST_PREFIX "fitting/" EXTRA_ARGS --warn NoTests)

# workflows tests (scan, coexistence, the resume store).
add_executable(granmix_workflows_tests
  workflows/point_store_test.cpp
  workflows/scan_test.cpp
  workflows/coexistence_test.cpp
  workflows/table_fits_test.cpp
  workflows/diagnostics_test.cpp)
target_link_libraries(granmix_workflows_tests PRIVATE granmix::workflows Catch2::Catch2WithMain)
granmix_set_warnings(granmix_workflows_tests)
catch_discover_tests(granmix_workflows_tests TEST_PREFIX "workflows/" EXTRA_ARGS --warn NoTests)
# CTest splits a discovered name at ';' into two tests that each match nothing and "passed"
# (nine did, and never ran): every TEST_CASE name must be free of it, and every discovered test
# runs with --warn NoTests, so a name that matches no test case fails.
add_test(NAME meta/test_case_names_survive_ctest
         COMMAND bash -c "! grep -rnE 'TEST_CASE\\(\"[^\"]*;' '${CMAKE_CURRENT_SOURCE_DIR}'")

if(GRANMIX_BUILD_PYTHON AND GRANMIX_BUILD_APPS)
  add_test(NAME python/pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python/pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRANMIX_CLI=$<TARGET_FILE:granmix>" TIMEOUT 600)
endif()

# Every public header compiles on its own (one translation unit per header).
file(GLOB_RECURSE GRANMIX_PUBLIC_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}
     ${PROJECT_SOURCE_DIR}/core/include/granmix/*.hpp
     ${PROJECT_SOURCE_DIR}/theory/include/granmix/*.hpp
     ${PROJECT_SOURCE_DIR}/sim-lite/include/granmix/*.hpp
     ${PROJECT_SOURCE_DIR}/fitting/include/granmix/*.hpp
     ${PROJECT_SOURCE_DIR}/workflows/include/granmix/*.hpp)
set(header_tus "")
foreach(h IN LISTS GRANMIX_PUBLIC_HEADERS)
  string(REGEX REPLACE "^.*/include/" "" include_name "${h}")
  string(MAKE_C_IDENTIFIER "${include_name}" id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp)
  file(WRITE ${tu}.in "#include <${include_name}>\n#include <${include_name}>  // twice: include guards\n")
  configure_file(${tu}.in ${tu} COPYONLY)
  list(APPEND header_tus ${tu})
endforeach()
add_library(granmix_header_check OBJECT ${header_tus})
target_link_libraries(granmix_header_check PRIVATE granmix::theory granmix::sim granmix::fitting granmix::workflows)
granmix_set_warnings(granmix_header_check)
add_test(NAME package/public_headers_compile_alone
         COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target granmix_header_check)

if(GRANMIX_BUILD_PYTHON AND GRANMIX_BUILD_APPS)
  add_test(NAME notebooks/execute
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/notebooks/run_notebooks.py
                   ${PROJECT_SOURCE_DIR}/notebooks ${CMAKE_CURRENT_BINARY_DIR}/notebook-figures
                   --check ${PROJECT_SOURCE_DIR}/docs/notebooks)
  set_tests_properties(notebooks/execute PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRANMIX_CLI=$<TARGET_FILE:granmix>;GRANMIX_NOTEBOOK_SIZE=small"
    TIMEOUT 900)
endif()
