// The counter-based random numbers of the engine (sim-lite/src/random.hpp): the
// ziggurat normals of the bath kicks against the exact normal distribution
// (moments and a Kolmogorov-Smirnov test against gsl_cdf_ugaussian_P), their
// independence, and their dependence on the counter alone.
#include "random.hpp"

#include <catch2/catch.hpp>
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

using granmix::sim::detail::CounterNormals;
using granmix::sim::detail::Stream;

namespace {

// The two normals of a kick, for counters (id, index) as the engine uses them.
std::vector<double> kick_normals(std::uint64_t seed, std::uint64_t ids, std::uint64_t indices) {
  std::vector<double> out;
  for (std::uint64_t id = 0; id < ids; ++id)
    for (std::uint64_t k = 0; k < indices; ++k) {
      CounterNormals normal(seed, Stream::bath_kick, id, k);
      out.push_back(normal.next());
      out.push_back(normal.next());
    }
  return out;
}

}  // namespace

TEST_CASE("kick normals follow the standard normal distribution", "[sim][random]") {
  const std::vector<double> x = kick_normals(7, 1000, 500);  // 10^6 values
  const auto n = static_cast<double>(x.size());
  double m1 = 0, m2 = 0, m4 = 0;
  for (double v : x) {
    REQUIRE(std::isfinite(v));
    m1 += v, m2 += v * v, m4 += v * v * v * v;
  }
  m1 /= n, m2 /= n, m4 /= n;
  // Standard errors of the sample moments of N(0, 1): 1/sqrt(n), sqrt(2/n), sqrt(96/n) for
  // the 4th moment (3); the bounds are 5 of them.
  CHECK(std::abs(m1) < 5.0 / std::sqrt(n));
  CHECK(std::abs(m2 - 1.0) < 5.0 * std::sqrt(2.0 / n));
  CHECK(std::abs(m4 - 3.0) < 5.0 * std::sqrt(96.0 / n));
  // Kolmogorov-Smirnov: sqrt(n) D < 1.95 fails with probability 0.001 for exact normals.
  std::vector<double> s = x;
  std::sort(s.begin(), s.end());
  double D = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double F = gsl_cdf_ugaussian_P(s[k]);
    D = std::max({D, F - static_cast<double>(k) / n, static_cast<double>(k + 1) / n - F});
  }
  CHECK(std::sqrt(n) * D < 1.95);
  // The tails are there: P(|x| > 3) = 2.70e-3.
  const auto beyond3 = std::count_if(x.begin(), x.end(), [](double v) { return std::abs(v) > 3.0; });
  CHECK(std::abs(static_cast<double>(beyond3) / n - 2.70e-3) < 5.0 * std::sqrt(2.70e-3 / n));
}

TEST_CASE("the two normals of a kick and of neighbouring counters are uncorrelated", "[sim][random]") {
  const std::vector<double> x = kick_normals(3, 200, 500);
  const double pairs = static_cast<double>(x.size() / 2);
  double within = 0, across = 0;
  for (std::size_t k = 0; k + 2 < x.size(); k += 2) {
    within += x[k] * x[k + 1];   // vx and vy of one kick
    across += x[k] * x[k + 2];   // the next kick index
  }
  CHECK(std::abs(within / pairs) < 5.0 / std::sqrt(pairs));
  CHECK(std::abs(across / pairs) < 5.0 / std::sqrt(pairs));
}

TEST_CASE("kick normals depend on the counter only", "[sim][random]") {
  auto draw = [](std::uint64_t seed, std::uint64_t id, std::uint64_t k, int count) {
    CounterNormals normal(seed, Stream::bath_kick, id, k);
    std::vector<double> v;
    for (int c = 0; c < count; ++c) v.push_back(normal.next());
    return v;
  };
  // 40 draws use several Philox blocks of the same counter.
  const auto a = draw(11, 5, 9, 40);
  CHECK(a == draw(11, 5, 9, 40));
  CHECK(std::count(a.begin(), a.end(), a[0]) == 1);
  CHECK(a != draw(12, 5, 9, 40));  // seed
  CHECK(a != draw(11, 6, 9, 40));  // particle
  CHECK(a != draw(11, 5, 10, 40));  // kick index
  const std::vector<double> first(a.begin(), a.begin() + 2);
  CHECK(first == draw(11, 5, 9, 2));  // later draws do not change earlier ones
}
