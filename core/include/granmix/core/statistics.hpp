#pragma once
// A measured value with its standard error: what every average granmix reports.
#include <cstddef>
#include <vector>

namespace granmix {

struct Estimate {
  double mean = 0, error = 0;
};

// Mean of independent values (blocks, replicas) and its standard error
// sqrt(sum (v - mean)^2 / (n (n - 1))); error 0 for fewer than two values, {0, 0} for none.
Estimate mean_and_standard_error(const std::vector<double>& values);

}  // namespace granmix

namespace granmix {

// Statistical inefficiency g = 1 + 2 sum_{t >= 1} (1 - t/n) C(t) of a correlated series (C the
// normalised autocorrelation, summed up to its first non-positive value: J. D. Chodera et al.,
// J. Chem. Theory Comput. 3, 26 (2007), Eq. 20); g >= 1, n / g independent samples. From `start`.
double statistical_inefficiency(const std::vector<double>& series, std::size_t start = 0);

// Automated equilibration detection: the start t0 (among `candidates` evenly spaced in the first
// half) that minimises the squared error of the mean over [t0, n), var(t0) g(t0) / (n - t0) — the
// marginal-standard-error rule (K. P. White, Simulation 69, 323 (1997)) with the statistical
// inefficiency of J. D. Chodera, J. Chem. Theory Comput. 12, 1799 (2016) for the correlations.
// The error comes from the correlation time, not from blocks.
struct EquilibratedSeries {
  std::size_t equilibration_index = 0;   // t0 (samples discarded as not yet stationary)
  double statistical_inefficiency = 1;   // g at t0 (in samples; correlation time (g - 1)/2 samples)
  double effective_samples = 0;          // (n - t0) / g
  Estimate mean;
};
EquilibratedSeries detect_equilibration(const std::vector<double>& series, std::size_t candidates = 50);

}  // namespace granmix
