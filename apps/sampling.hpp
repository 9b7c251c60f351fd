#pragma once
// What `granmix sample` and `granmix scan` share: the run flags, building the
// sampler's model and initial state from them, and the result formats.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <array>
#include <string>
#include <vector>

#include "common.hpp"
#include "granmix/sim/sampler.hpp"
#include "granmix/workflows/chi_table.hpp"
#include "granmix/workflows/start.hpp"

namespace granmix::cli {

struct RunFlags {
  ModelFlags model;
  std::size_t N = 4000;
  double aspect = 1.0;
  double dt = 0.01;
  double time = 20.0;
  double equilibrate = 5.0;
  double sample_interval = 0.1;
  int blocks = 10;
  std::uint64_t seed = 1;
  double rc = 1.25;
  double profile_bin = 2.2;
  double elastic_threshold = 1e-7;
  std::string kick_schedule = "staggered";  // sim::KickSchedule (docs/sampler.md §3)
  double a_x = 0.0, a_y = 0.0;
  bool allow_large_dt = false;
  // Run length chosen by the data (docs/sampler.md §6a): --target-error E for every key of
  // sim::kTargetNames, --target KEY=E per key (wins), --max-time (default 10 x --time).
  double target_error = 0.0;
  std::vector<std::string> targets;
  double max_time = 0.0;

  void add_to(CLI::App& app);
  // The smoke-test caps GRANMIX_MAX_N / GRANMIX_MAX_TIME (apply_run_caps), before anything runs;
  // cap_N = false for a start read from a file (its N is the file's).
  void apply_caps(const std::string& command, bool cap_N = true);
  sim::ModelParameters sim_model() const;  // throws ParameterError
  sim::SampleOptions sample_options() const;
  std::array<double, 5> target_errors() const;  // per sim::kTargetNames; throws ParameterError
  // The initial state `kind` (fluid | s1 | hex-patches | slab | FILE) as these flags give it.
  workflows::StartSpec start(const std::string& kind) const;
  nlohmann::json to_json() const;
};


// The chi-table format: granmix::workflows chi_table.hpp (chi_table_header, chi_table_row).
using workflows::branch_of;
using workflows::chi_table_header;
using workflows::chi_table_row;

}  // namespace granmix::cli
