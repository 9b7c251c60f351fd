// Tests of core/src/statistics.cpp: mean and standard error.
#include <catch2/catch.hpp>

#include <cmath>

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
