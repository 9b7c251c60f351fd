#include "granmix/core/statistics.hpp"

#include <gsl/gsl_fft_halfcomplex.h>
#include <gsl/gsl_fft_real.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace granmix {

Estimate mean_and_standard_error(const std::vector<double>& values) {
  Estimate e;
  if (values.empty()) return e;
  for (double v : values) e.mean += v;
  e.mean /= static_cast<double>(values.size());
  if (values.size() < 2) return e;
  double ss = 0;
  for (double v : values) ss += (v - e.mean) * (v - e.mean);
  const double n = static_cast<double>(values.size());
  e.error = std::sqrt(ss / (n * (n - 1.0)));
  return e;
}

}  // namespace granmix

namespace granmix {

namespace {
// Sum_k y_k y_{k+t} for t = 0 .. n-1 of y = x[start:] - mean: by FFT (zero-padded to a power
// of two >= 2n, so the circular correlation is the linear one), O(n log n). The direct sum is
// O(n^2) on a trending series, whose autocorrelation stays positive for ~n/2 lags: hours at
// 1e6 snapshots, paid at the end of every run and at every block of a targeted one.
std::vector<double> autocovariance_sums(const std::vector<double>& x, std::size_t start, double mean) {
  const std::size_t n = x.size() - start;
  std::size_t size = 1;
  while (size < 2 * n) size <<= 1;
  std::vector<double> data(size, 0.0);
  for (std::size_t k = 0; k < n; ++k) data[k] = x[start + k] - mean;
  gsl_fft_real_radix2_transform(data.data(), 1, size);
  // Half-complex layout: data[0], data[size/2] real; data[i], data[size-i] = Re, Im of bin i.
  data[0] *= data[0];
  data[size / 2] *= data[size / 2];
  for (std::size_t i = 1; i < size / 2; ++i) {
    data[i] = data[i] * data[i] + data[size - i] * data[size - i];
    data[size - i] = 0.0;
  }
  gsl_fft_halfcomplex_radix2_inverse(data.data(), 1, size);  // includes the 1/size
  data.resize(n);
  return data;
}
}  // namespace

double statistical_inefficiency(const std::vector<double>& x, std::size_t start) {
  if (start >= x.size() || x.size() - start < 3) return 1.0;
  const std::size_t n = x.size() - start;
  double mean = 0.0;
  for (std::size_t k = start; k < x.size(); ++k) mean += x[k];
  mean /= static_cast<double>(n);
  double var = 0.0;
  for (std::size_t k = start; k < x.size(); ++k) var += (x[k] - mean) * (x[k] - mean);
  var /= static_cast<double>(n);
  if (!(var > 0.0)) return 1.0;
  const std::vector<double> sums = autocovariance_sums(x, start, mean);
  double g = 1.0;
  for (std::size_t t = 1; t < n - 1; ++t) {
    const double c = sums[t] / (static_cast<double>(n - t) * var);
    if (c <= 0.0) break;  // first zero crossing: the rest is noise (Chodera et al. 2007)
    g += 2.0 * c * (1.0 - static_cast<double>(t) / static_cast<double>(n));
  }
  return std::max(1.0, g);
}

EquilibratedSeries detect_equilibration(const std::vector<double>& x, std::size_t candidates) {
  EquilibratedSeries best;
  const std::size_t n = x.size();
  if (n < 4) {
    best.mean = mean_and_standard_error(x);
    best.effective_samples = static_cast<double>(n);
    return best;
  }
  candidates = std::max<std::size_t>(1, candidates);
  // The start t0 minimising the squared error of the mean, var(t0) g(t0) / (n - t0): White's
  // marginal-standard-error rule with Chodera's statistical inefficiency for the correlations.
  // (Maximising N_eff = (n - t0)/g alone ignores the variance a short, steep transient adds.)
  double best_error2 = -1.0;
  auto stats = [&](std::size_t t0, double* mean, double* var) {
    const std::size_t m = n - t0;
    double s = 0.0, ss = 0.0;
    for (std::size_t k = t0; k < n; ++k) s += x[k];
    *mean = s / static_cast<double>(m);
    for (std::size_t k = t0; k < n; ++k) ss += (x[k] - *mean) * (x[k] - *mean);
    *var = ss / static_cast<double>(m - 1);
  };
  for (std::size_t k = 0; k < candidates; ++k) {
    const std::size_t t0 = k * (n / 2) / candidates;  // t0 in the first half
    if (k > 0 && t0 == best.equilibration_index) continue;
    double mean, var;
    stats(t0, &mean, &var);
    const double g = statistical_inefficiency(x, t0);
    const double error2 = var * g / static_cast<double>(n - t0);
    if (best_error2 < 0.0 || error2 < best_error2) {
      best_error2 = error2;
      best.equilibration_index = t0;
      best.statistical_inefficiency = g;
      best.effective_samples = static_cast<double>(n - t0) / g;
      best.mean = {mean, std::sqrt(error2)};
    }
  }
  return best;
}

}  // namespace granmix
