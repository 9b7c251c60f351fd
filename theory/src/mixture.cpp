#include "granmix/theory/mixture.hpp"

#include <cmath>
#include <utility>

#include "granmix/core/errors.hpp"

namespace granmix::theory {

void ContactValues::validate() const {
  const std::pair<const char*, double> pairs[] = {{"chi_SS", SS}, {"chi_LS", LS}, {"chi_LL", LL}};
  for (auto [name, value] : pairs) {
    if (!std::isfinite(value)) throw ParameterError(name, value, "(finite numbers only)");
    if (!(value >= 0.0)) throw ParameterError(name, value, "[0, inf)");
  }
}

}  // namespace granmix::theory
