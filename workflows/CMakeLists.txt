# granmix::workflows — what the CLI and Python both run: scans (plan, resume store,
# threads), direct coexistence (replicas, phases, calibration) and its (alpha, T_b) scan,
# initial states by name, the chi-table rows. MPI stays in apps/ (a thin edge).
granmix_add_library(workflows
  src/start.cpp
  src/chi_table.cpp
  src/point_store.cpp
  src/scan.cpp
  src/coexistence.cpp
  src/table_fits.cpp
  src/analyze.cpp
  src/diagnostics.cpp
  src/records.cpp
  src/run_directory.cpp)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
target_link_libraries(granmix_workflows
  PUBLIC granmix_sim granmix_fitting granmix_theory granmix_core
  PUBLIC nlohmann_json::nlohmann_json  # sample_summary.hpp returns a JSON
  PRIVATE fmt::fmt Threads::Threads)
