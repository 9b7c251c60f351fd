// Tests of core/src/statistics.cpp: mean and standard error.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "granmix/core/statistics.hpp"

using namespace granmix;

TEST_CASE("mean and standard error of a few values", "[statistics]") {
  // 1, 2, 3, 4: mean 2.5, sample variance 5/3, standard error sqrt(5/12) (by hand).
  const Estimate e = mean_and_standard_error({1, 2, 3, 4});
  CHECK(e.mean == 2.5);
  CHECK(e.error == Approx(std::sqrt(5.0 / 12.0)).epsilon(1e-15));
  CHECK(mean_and_standard_error({7}).mean == 7);
  CHECK(mean_and_standard_error({7}).error == 0);
  CHECK(mean_and_standard_error({}).mean == 0);
}

namespace {
// An AR(1) series x_k = rho x_{k-1} + sqrt(1 - rho^2) z_k (unit variance): its statistical
// inefficiency is exactly (1 + rho) / (1 - rho) (the integrated autocorrelation of rho^t).
std::vector<double> ar1(std::size_t n, double rho, std::uint64_t seed, double offset = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<double> x(n);
  double v = z(rng);
  for (auto& e : x) e = offset + (v = rho * v + std::sqrt(1 - rho * rho) * z(rng));
  return x;
}
}  // namespace

TEST_CASE("statistical inefficiency of AR(1) series and white noise", "[statistics][timeseries]") {
  // (At rho = 0.95 the first-zero-crossing sum runs ~20 % high: positive noise past the decay.)
  for (double rho : {0.5, 0.8, 0.9}) {
    const double exact = (1 + rho) / (1 - rho);
    double mean_g = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) mean_g += granmix::statistical_inefficiency(ar1(50000, rho, seed)) / 5;
    INFO("rho " << rho << ": g " << mean_g << " vs " << exact);
    CHECK(mean_g == Approx(exact).epsilon(0.1));
  }
  const double g_white = granmix::statistical_inefficiency(ar1(20000, 0.0, 3));
  CHECK(g_white >= 1.0);
  CHECK(g_white < 1.1);
}

namespace {
// The O(n^2) definition, summed directly: the reference for the FFT path of the library.
double direct_statistical_inefficiency(const std::vector<double>& x, std::size_t start) {
  const std::size_t n = x.size() - start;
  double mean = 0, var = 0;
  for (std::size_t k = start; k < x.size(); ++k) mean += x[k] / static_cast<double>(n);
  for (std::size_t k = start; k < x.size(); ++k) var += (x[k] - mean) * (x[k] - mean) / static_cast<double>(n);
  double g = 1;
  for (std::size_t t = 1; t < n - 1; ++t) {
    double c = 0;
    for (std::size_t k = start; k + t < x.size(); ++k) c += (x[k] - mean) * (x[k + t] - mean);
    c /= static_cast<double>(n - t) * var;
    if (c <= 0) break;
    g += 2 * c * (1 - static_cast<double>(t) / static_cast<double>(n));
  }
  return std::max(1.0, g);
}
}  // namespace

TEST_CASE("statistical inefficiency: the FFT path equals the direct sum", "[statistics][timeseries]") {
  // Stationary, correlated, and trending (a cooling run: positive autocorrelation to ~n/2 lags,
  // the case whose direct sum is O(n^2)); odd and power-of-two lengths; from several starts.
  for (std::size_t n : {1000, 1024, 3001}) {
    std::vector<double> trend = ar1(n, 0.3, 7, 0.0);
    for (std::size_t k = 0; k < n; ++k) trend[k] += 10.0 / (1.0 + 0.01 * static_cast<double>(k));
    for (const auto& x : {ar1(n, 0.0, 1), ar1(n, 0.9, 2), trend})
      for (std::size_t start : {std::size_t{0}, n / 3}) {
        INFO("n = " << n << ", start = " << start);
        CHECK(granmix::statistical_inefficiency(x, start) ==
              Approx(direct_statistical_inefficiency(x, start)).epsilon(1e-9));
      }
  }
  CHECK(direct_statistical_inefficiency(ar1(1000, 0.0, 1), 0) < 1.2);  // the reference is not degenerate
}

TEST_CASE("equilibration detection discards a transient and reports honest errors", "[statistics][timeseries]") {
  // A relaxation from 10x the stationary value (as a run started at T = 10 T_b), decaying over 100
  // samples, on top of correlated noise: the detected start lies past the transient and the mean is
  // the stationary one within its reported error.
  int within = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::vector<double> x = ar1(4000, 0.8, 100 + seed, 1.0);
    for (std::size_t k = 0; k < x.size(); ++k) x[k] += 9.0 * std::exp(-static_cast<double>(k) / 100.0);
    const granmix::EquilibratedSeries e = granmix::detect_equilibration(x);
    // What the kept part of the transient biases the mean by stays below the reported error (Chodera's
    // rule maximises the effective samples; it trades a bias well below one error for the variance).
    double bias = 0.0;
    for (std::size_t k = e.equilibration_index; k < x.size(); ++k) bias += 9.0 * std::exp(-static_cast<double>(k) / 100.0);
    bias /= static_cast<double>(x.size() - e.equilibration_index);
    CHECK(bias < e.mean.error);  // issue 17: within the reported error of the stationary value
    CHECK(e.equilibration_index <= 2000);
    within += std::abs(e.mean.mean - 1.0) <= 2.0 * e.mean.error;
    CHECK(e.effective_samples < static_cast<double>(x.size() - e.equilibration_index));
  }
  CHECK(within >= 16);  // ~95 % of 2-sigma intervals cover the truth
  // Error honesty: the spread of the means over many series matches the reported error within 30 %.
  std::vector<double> means, errors;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const granmix::EquilibratedSeries e = granmix::detect_equilibration(ar1(2000, 0.9, 5000 + seed));
    means.push_back(e.mean.mean);
    errors.push_back(e.mean.error);
  }
  const granmix::Estimate spread = granmix::mean_and_standard_error(means);
  const double sd = spread.error * std::sqrt(static_cast<double>(means.size()));
  const double reported = granmix::mean_and_standard_error(errors).mean;
  INFO("spread of the means " << sd << ", mean reported error " << reported);
  CHECK(reported == Approx(sd).epsilon(0.3));
}
