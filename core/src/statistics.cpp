#include "granmix/core/statistics.hpp"

#include <cmath>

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
