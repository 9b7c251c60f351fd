// Tests of core/src/errors.cpp: one message shape for every bad value.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "granmix/core/errors.hpp"

using namespace granmix;

TEST_CASE("format_number is the shortest text that reads back to the same double", "[errors]") {
  for (double v : {0.1, 1.0 / 3.0, 0.476, 1e-300, 6.02214076e23, -2.5, 0.8800000000000405}) {
    const std::string text = format_number(v);
    CHECK(std::strtod(text.c_str(), nullptr) == v);
    CHECK(text.size() <= 24);
  }
  CHECK(format_number(0.5) == "0.5");
  CHECK(format_number(std::nan("")) == "nan");
  CHECK(format_number(-std::numeric_limits<double>::infinity()) == "-inf");
}

TEST_CASE("a ParameterError names parameter, value and range once", "[errors]") {
  const ParameterError e("blocks", 1.0, "[2, 1000000]");
  CHECK(std::string(e.what()) == "blocks = 1 is outside the allowed range [2, 1000000]");
  CHECK(e.parameter() == "blocks");
  CHECK(e.value() == "1");
  CHECK(e.allowed() == "[2, 1000000]");
}

TEST_CASE("require_parameter refuses out-of-range and non-finite values", "[errors]") {
  CHECK_NOTHROW(require_parameter(true, "phi", 0.5, "(0, 1)"));
  CHECK_THROWS_WITH(require_parameter(false, "phi", 1.5, "(0, 1)"),
                    "phi = 1.5 is outside the allowed range (0, 1)");
  // A NaN passes every comparison the caller might have written the wrong way round.
  CHECK_THROWS_WITH(require_parameter(true, "phi", std::nan(""), "(0, 1)"), Catch::Contains("phi = nan") &&
                                                                                Catch::Contains("finite"));
}

TEST_CASE("the error categories are distinct", "[errors]") {
  // The CLI maps them to exit codes 2, 2, 3 and 1: none may be caught as another.
  CHECK_THROWS_AS(throw InputError("x"), std::runtime_error);
  try {
    throw NoSolution("no steady state");
  } catch (const InputError&) {
    FAIL("NoSolution caught as InputError");
  } catch (const FileError&) {
    FAIL("NoSolution caught as FileError");
  } catch (const NoSolution&) {
    SUCCEED();
  }
}
