#include "granmix/workflows/diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace granmix::workflows {

bool stationary(const sim::ModelParameters& m) {
  const bool dissipative = m.alpha[0] < 1 || m.alpha[1] < 1 || m.alpha[2] < 1;
  return !(m.gamma == 0 && dissipative && m.delta == 0);
}

std::vector<RunDiagnostic> run_diagnostics(const sim::SampleResult& r, const sim::ModelParameters& model) {
  std::vector<RunDiagnostic> out;
  if (!stationary(model))
    out.push_back({"warning",
                   "free cooling (gamma = 0 with alpha < 1): T decays during the run, so the means and block errors "
                   "describe a drifting run, not a steady state; see timeseries.csv (and granmix hcs for the "
                   "homogeneous cooling state)"});
  // The production should be stationary from its start: say so when the time series is not
  // (a targeted run discards the transient it detects: nothing to warn about). Without a bath
  // or losses T is a constant of the motion and its series is round-off, whose drift any
  // detector calls a trend: then the species' temperatures, which do relax, are examined.
  bool conserved = false;
  if (!r.series.empty()) {
    double lo = r.series.front().T, hi = lo;
    for (const auto& row : r.series) lo = std::min(lo, row.T), hi = std::max(hi, row.T);
    conserved = hi - lo <= 1e-9 * std::abs(hi);
  }
  // One component with T conserved: its one temperature is T, round-off again; nothing relaxes.
  const bool nothing_to_judge = conserved && (r.N_S == 0 || r.N_L == 0);
  if (!r.target.active && r.series.size() >= 20 && !nothing_to_judge) {
    int which = 2;  // T_S, T_L, T
    if (conserved)
      which = r.temperature_series[0].equilibration_index >= r.temperature_series[1].equilibration_index ? 0 : 1;
    const auto& e = r.temperature_series[which];
    if (e.equilibration_index > r.series.size() / 10) {
      const double t_eq = static_cast<double>(e.equilibration_index) * r.snapshot_interval;
      const char* names[3] = {"T_S", "T_L", "T"};
      out.push_back({"equilibration_warning",
                     fmt::format("{} was still relaxing for the first {:.3g} time units of production (detected by the "
                                 "marginal-standard-error rule, docs/sampler.md §6): the block averages include that transient; timeseries.{} gives "
                                 "the mean after it; lengthen --equilibrate",
                                 names[which], t_eq, names[which])});
    }
  }
  // Errors from too little data (docs/sampler.md §6): a series with few independent samples, or
  // blocks shorter than a few correlation times, gives errors that are too small (N = 1000,
  // alpha = 1, gamma = 1, 4 time units in 10 blocks: T's spread over 20 seeds is 1.7 times its
  // block error). The correlation time estimated from such a series is itself low, so this
  // says less than it should, never more. A conserved T has no error to judge.
  if (!r.series.empty() && r.blocks > 0) {
    const double block = (r.production_end - r.production_start) / r.blocks;
    const char* names[3] = {"T_S", "T_L", "T"};
    int worst = -1;
    double worst_samples = 0, worst_tau = 0;
    for (int k = 0; k < 3; ++k) {
      if ((k == 0 && r.N_S == 0) || (k == 1 && r.N_L == 0) || (k == 2 && conserved)) continue;
      const auto& e = r.temperature_series[k];
      const double tau = 0.5 * (e.statistical_inefficiency - 1.0) * r.snapshot_interval;
      const bool few = e.effective_samples < kMinEffectiveSamples;
      const bool short_blocks = !r.target.active && block < kMinBlockCorrelationTimes * tau;
      if ((few || short_blocks) && (worst < 0 || e.effective_samples < worst_samples))
        worst = k, worst_samples = e.effective_samples, worst_tau = tau;
    }
    if (worst >= 0)
      out.push_back({"error_warning",
                     fmt::format("the errors may be too small: {} has {:.3g} independent samples in the production "
                                 "(correlation time {:.3g}, blocks of {:.3g}); honest errors need at least {:g} of "
                                 "them and blocks of at least {:g} correlation times: lengthen --time (or use "
                                 "--target-error)",
                                 names[worst], worst_samples, worst_tau, block, kMinEffectiveSamples,
                                 kMinBlockCorrelationTimes)});
  }
  if (r.target.active && !r.target.reached) {
    std::string missed;
    for (int k = 0; k < 5; ++k)
      if (r.target.target[k] > 0 && r.target.relative_error[k] > r.target.target[k])
        missed += fmt::format("{}{} {:.3g} > {:.3g}", missed.empty() ? "" : ", ", sim::kTargetNames[k],
                              r.target.relative_error[k], r.target.target[k]);
    out.push_back({"target_warning",
                   fmt::format("--max-time {:.6g} reached before the target errors ({}); the errors reported are the "
                               "achieved ones: raise --max-time",
                               r.production_end - r.production_start,
                               missed.empty() ? "fewer than 4 blocks after equilibration" : missed)});
  }
  return out;
}

std::vector<RunDiagnostic> dsmc_diagnostics(const sim::DsmcResult& r) {
  std::vector<RunDiagnostic> out;
  const char* names[3] = {"T_S", "T_L", "T"};
  int worst = -1;
  for (int k = 0; k < 3; ++k) {
    if ((k == 0 && r.N_S == 0) || (k == 1 && r.N_L == 0) || r.effective_samples[k] <= 0) continue;
    const bool few = r.effective_samples[k] < kMinEffectiveSamples;
    const bool short_blocks = r.block_time < kMinBlockCorrelationTimes * r.correlation_time[k];
    if ((few || short_blocks) && (worst < 0 || r.effective_samples[k] < r.effective_samples[worst])) worst = k;
  }
  if (worst >= 0)
    out.push_back({"error_warning",
                   fmt::format("the errors may be too small: {} has {:.3g} independent samples in the production "
                               "(correlation time {:.3g}, blocks of {:.3g}); honest errors need at least {:g} of "
                               "them and blocks of at least {:g} correlation times: lengthen --time (or lower --blocks)",
                               names[worst], r.effective_samples[worst], r.correlation_time[worst], r.block_time,
                               kMinEffectiveSamples, kMinBlockCorrelationTimes)});
  return out;
}

}  // namespace granmix::workflows
