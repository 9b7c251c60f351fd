#include "granmix/core/errors.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace granmix {

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  // Shortest representation among %.6g..%.17g that round-trips.
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

ParameterError::ParameterError(std::string parameter, const std::string& value, std::string allowed)
    : std::invalid_argument(parameter + " = " + value + " is outside the allowed range " + allowed),
      parameter_(std::move(parameter)),
      value_(value),
      allowed_(std::move(allowed)) {}

ParameterError::ParameterError(std::string parameter, double value, std::string allowed)
    : ParameterError(std::move(parameter), format_number(value), std::move(allowed)) {}

void require_parameter(bool in_range, const std::string& parameter, double value, const std::string& allowed) {
  if (!std::isfinite(value)) throw ParameterError(parameter, value, allowed + " (finite numbers only)");
  if (!in_range) throw ParameterError(parameter, value, allowed);
}

}  // namespace granmix
