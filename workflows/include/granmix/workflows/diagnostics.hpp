#pragma once
// What a finished sampler run says about itself (the CLI's summary.json warnings, Python's
// SampleResult.warnings): a run that cannot be a steady state, a production that was still
// relaxing, a target error not reached. One judgement for every caller.
#include <string>
#include <vector>

#include "granmix/sim/dsmc.hpp"
#include "granmix/sim/model.hpp"
#include "granmix/sim/sampler.hpp"

namespace granmix::workflows {

struct RunDiagnostic {
  std::string key;      // summary.json key: one of kDiagnosticKeys
  std::string message;  // what happened and what to do
};
// Every key run_diagnostics may give, in the order the CLI prints them.
inline constexpr const char* kDiagnosticKeys[] = {"warning", "equilibration_warning", "error_warning",
                                                  "target_warning"};

// An error from too little data comes out too small: block errors need blocks of at least
// kMinBlockCorrelationTimes correlation times, and every error at least kMinEffectiveSamples
// independent samples (docs/sampler.md §6; below them `error_warning`).
inline constexpr double kMinEffectiveSamples = 20;
inline constexpr double kMinBlockCorrelationTimes = 5;

// Free cooling (gamma = 0, some alpha < 1, no Delta driving) has no steady state.
bool stationary(const sim::ModelParameters& model);

// The warnings of a run of `model` that gave `result` (empty: nothing to say). Thresholds:
// docs/sampler.md §6 (a detected equilibration beyond a tenth of the production's snapshots
// of an untargeted run, with at least 20 of them; the two above for the errors of T_S, T_L, T).
std::vector<RunDiagnostic> run_diagnostics(const sim::SampleResult& result, const sim::ModelParameters& model);

// The same judgement of a DSMC run's errors (docs/dsmc.md §4): `error_warning` when T_S, T_L or T
// has fewer than kMinEffectiveSamples independent samples or blocks shorter than
// kMinBlockCorrelationTimes correlation times (N = 2000, 4 time units in 10 blocks: the spread of
// T_S over 20 seeds is 2.0 times its block error).
std::vector<RunDiagnostic> dsmc_diagnostics(const sim::DsmcResult& result);

}  // namespace granmix::workflows
