// Tests of theory/src/mixture.cpp: the contact values' validation (the mixture itself
// is core's: tests/core/model_test.cpp).
#include <catch2/catch.hpp>

#include "granmix/core/errors.hpp"
#include "granmix/theory/mixture.hpp"

using namespace granmix::theory;

TEST_CASE("contact values must be finite and non-negative", "[mixture][errors]") {
  CHECK_NOTHROW((ContactValues{1.0, 2.0, 0.0}.validate()));
  CHECK_THROWS_WITH((ContactValues{1.0, -0.5, 1.0}.validate()), Catch::Contains("chi_LS = -0.5"));
  CHECK_THROWS_AS((ContactValues{std::nan(""), 1.0, 1.0}.validate()), granmix::ParameterError);
}
