#pragma once
// What a finished sampler run says about itself (the CLI's summary.json warnings, Python's
// SampleResult.warnings): a run that cannot be a steady state, a production that was still
// relaxing, a target error not reached. One judgement for every caller.
#include <string>
#include <vector>

#include "granmix/sim/model.hpp"
#include "granmix/sim/sampler.hpp"

namespace granmix::workflows {

struct RunDiagnostic {
  std::string key;      // summary.json key: "warning", "equilibration_warning", "target_warning"
  std::string message;  // what happened and what to do
};

// Free cooling (gamma = 0, some alpha < 1, no Delta driving) has no steady state.
bool stationary(const sim::ModelParameters& model);

// The warnings of a run of `model` that gave `result` (empty: nothing to say). Thresholds:
// docs/sampler.md §6 (a detected equilibration beyond a tenth of the production's snapshots
// of an untargeted run, with at least 20 of them).
std::vector<RunDiagnostic> run_diagnostics(const sim::SampleResult& result, const sim::ModelParameters& model);

}  // namespace granmix::workflows
