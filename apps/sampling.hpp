#pragma once
// What `granmix sample` and `granmix scan` share: the run flags, building the
// sampler's model and initial state from them, and the result formats.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "common.hpp"
#include "granmix/sim/sampler.hpp"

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
  double a_x = 0.0, a_y = 0.0;
  bool allow_large_dt = false;

  void add_to(CLI::App& app);
  sim::ModelParameters sim_model() const;  // throws ParameterError
  sim::SampleOptions sample_options() const;
  nlohmann::json to_json() const;
};

// The initial state `init` (fluid | s1 | hex-patches | slab | FILE) at `phi`.
sim::Configuration initial_configuration(const RunFlags& f, const sim::ModelParameters& m, const std::string& init,
                                         double phi, std::uint64_t seed);

// "fluid" or "s1": the branch a run belongs to in a chi table.
std::string branch_of(const std::string& init);

// The JSON summary of a run (every average with <key>_err).
nlohmann::json summary_json(const sim::SampleResult& r);

// Version of summary.json (docs/sampler.md §5): 2 = chi_ij is the collision route.
inline constexpr int kSummaryFormatVersion = 2;

// The chi-table columns and one row (the format `predict --chi-table` reads);
// granmix writes chi_table_preamble() (the run's model) above the header.
std::string chi_table_header();
std::string chi_table_row(const std::string& branch, const sim::SampleResult& r);

}  // namespace granmix::cli
