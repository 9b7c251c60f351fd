#pragma once
// The record of one sampler run: the numbers of `granmix sample`'s summary.json and of
// Python's SampleResult, built in one place so the two never drift apart (docs/sampler.md §5).
#include <nlohmann/json.hpp>

#include "granmix/sim/model.hpp"
#include "granmix/sim/sampler.hpp"

namespace granmix::workflows {

// Version of summary.json (docs/sampler.md §5): 2 = chi_ij is the collision route,
// chi_ij_contact the contact route (version 1 used chi_ij for the contact route).
inline constexpr int kSummaryFormatVersion = 2;

// Every average as <key> and <key>_err, per-pair rates as {"SS": {mean, error}, ...}, the
// time-series statistics, a targeted run's report, `stationary` and the warnings of
// run_diagnostics (diagnostics.hpp) under their keys. Callers add provenance (and validation).
nlohmann::json sample_summary(const sim::SampleResult& result, const sim::ModelParameters& model);

// Per ordered pair ij, {"SS": {mean, error}, "SL": ..., "LS": ..., "LL": ...}: the one shape of
// collision_frequency and energy_loss_per_collision in sample's and dsmc's JSON.
nlohmann::json per_ordered_pair(const std::array<Estimate, 4>& values);

}  // namespace granmix::workflows
