#pragma once
// A measured value with its standard error: what every average granmix reports.
#include <vector>

namespace granmix {

struct Estimate {
  double mean = 0, error = 0;
};

// Mean of independent values (blocks, replicas) and its standard error
// sqrt(sum (v - mean)^2 / (n (n - 1))); error 0 for fewer than two values, {0, 0} for none.
Estimate mean_and_standard_error(const std::vector<double>& values);

}  // namespace granmix
