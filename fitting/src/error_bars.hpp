#pragma once
// The one rule every weighted fit applies to its error bars (docs/fitting.md §2).
#include <cmath>
#include <string>

#include "granmix/core/errors.hpp"

namespace granmix::fitting::detail {

// An error bar a least-squares fit can weigh: > 0, and not below 1e-12 of its value (nor
// below 1e-150): finer than a double resolves, such an error is a units mistake, and its
// squared inverse weight overflows chi2 to inf.
inline void require_usable_error(double value, double error, const std::string& what) {
  if (!(error > 0))
    throw InputError(what + " = " + format_number(error) + " must be > 0");
  if (!(error >= 1e-12 * std::abs(value) && error >= 1e-150))
    throw InputError(what + " = " + format_number(error) + " is below 1e-12 of its value " + format_number(value) +
                     " (finer than double precision; no fit can weigh it: is it in the value's units?)");
}

}  // namespace granmix::fitting::detail
