#include "granmix/core/model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "granmix/core/errors.hpp"

namespace granmix {
namespace {
void require_finite(const char* name, double v) {
  if (!std::isfinite(v)) throw ParameterError(name, v, "(finite numbers only)");
}
}  // namespace

void Mixture::validate() const {
  require_finite("q", size_ratio);
  if (!(size_ratio > 0.0 && size_ratio <= 1.0)) throw ParameterError("q", size_ratio, "(0, 1]");
  require_finite("xs", small_fraction);
  if (!(small_fraction >= 0.0 && small_fraction <= 1.0))
    throw ParameterError("xs", small_fraction, "[0, 1]");
  if (mass_ratio) {
    require_finite("mass-ratio", *mass_ratio);
    // Beyond 1e6 either way the solvers and samplers lose the lighter species to round-off (a
    // 1e-300 mass gave a singular Jacobian or a NaN a2); no granular mixture is that disparate.
    if (!(*mass_ratio >= 1e-6 && *mass_ratio <= 1e6)) throw ParameterError("mass-ratio", *mass_ratio, "[1e-6, 1e6]");
  }
  if (contact_rule == ContactRule::explicit_value) {
    require_finite("sigma-ls", explicit_sigma_LS);
    // A pair distance below the smaller diameter or above the larger one is
    // not a binary disk model any more (the sampler could not place the S1 cell).
    if (!(explicit_sigma_LS >= size_ratio && explicit_sigma_LS <= 1.0))
      throw ParameterError("sigma-ls", explicit_sigma_LS,
                           "[q, 1] = [" + format_number(size_ratio) + ", 1] (units of sigma_L)");
  }
}

bool Mixture::IsValid(std::string* error) const {
  try {
    validate();
    return true;
  } catch (const ParameterError& e) {
    if (error) *error = e.what();
    return false;
  }
}

double Mixture::contact_distance(int i, int j) const {
  if (i == j) return diameter(i);
  switch (contact_rule) {
    case ContactRule::geometric: return std::sqrt(diameter(kSmall) * diameter(kLarge));
    case ContactRule::additive: return 0.5 * (diameter(kSmall) + diameter(kLarge));
    case ContactRule::explicit_value: return explicit_sigma_LS;
  }
  return 0.0;
}

double Mixture::number_density(double area_fraction) const {
  double second_moment = 0.0;
  for (int i = 0; i < kSpecies; ++i) second_moment += number_fraction(i) * diameter(i) * diameter(i);
  return 4.0 * area_fraction / (std::numbers::pi * second_moment);
}

void Restitution::validate() const {
  const std::pair<const char*, double> pairs[] = {{"alpha-ss", SS}, {"alpha-ls", LS}, {"alpha-ll", LL}};
  const bool uniform = SS == LS && LS == LL;
  for (auto [name, value] : pairs) {
    const char* reported = uniform ? "alpha" : name;
    require_finite(reported, value);
    if (!(value > 0.0 && value <= 1.0)) throw ParameterError(reported, value, "(0, 1]");
  }
}

void Driving::validate() const {
  require_finite("gamma", gamma);
  if (!(gamma >= 0.0)) throw ParameterError("gamma", gamma, "[0, inf)");
  require_finite("Tb", bath_temperature);
  if (!(bath_temperature > 0.0)) throw ParameterError("Tb", bath_temperature, "(0, inf)");
  require_finite("delta", delta);
  if (!(delta >= 0.0 && delta <= 1e6)) throw ParameterError("delta", delta, "[0, 1e6]");
}

std::string to_string(ContactRule rule) {
  switch (rule) {
    case ContactRule::geometric: return "geometric";
    case ContactRule::additive: return "additive";
    case ContactRule::explicit_value: return "explicit";
  }
  return "?";
}

std::string to_string(DrivingModel model) {
  return model == DrivingModel::langevin ? "langevin" : "white-noise";
}

double s1_lattice_constant(const Mixture& m, double area_fraction) {
  const double sS = m.diameter(kSmall), sL = m.diameter(kLarge);
  return std::sqrt(std::numbers::pi * (sS * sS + sL * sL) / (4.0 * area_fraction));
}

S1ClosePacking s1_close_packing(const Mixture& m) {
  m.validate();
  const double ll = m.contact_distance(kLarge, kLarge), ls = std::sqrt(2.0) * m.contact_distance(kSmall, kLarge);
  S1ClosePacking cp;
  cp.lattice_constant = std::max(ll, ls);
  cp.limiting_pair = std::abs(ll - ls) <= 1e-12 ? "LL+LS" : ll > ls ? "LL" : "LS";
  const double sS = m.diameter(kSmall), sL = m.diameter(kLarge);
  cp.area_fraction = std::numbers::pi * (sS * sS + sL * sL) / (4.0 * cp.lattice_constant * cp.lattice_constant);
  return cp;
}

std::array<std::size_t, 2> species_counts(double small_fraction, std::size_t N) {
  if (!(small_fraction >= 0 && small_fraction <= 1)) throw ParameterError("xs", small_fraction, "[0, 1]");
  const auto NS = static_cast<std::size_t>(std::llround(small_fraction * static_cast<double>(N)));
  // x_S = 0 or 1 exactly: one component, asked for. Otherwise a mixture was asked for.
  if (N >= 2 && small_fraction > 0 && small_fraction < 1 && (NS == 0 || NS >= N)) {
    const double n = static_cast<double>(N);
    throw ParameterError("xs", small_fraction,
                         "{0, 1} (one component) or [" + format_number(0.5 / n) + ", " + format_number(1 - 0.5 / n) + ") for N = " +
                             format_number(n) + ": round(x_S N) leaves no " + (NS == 0 ? "small" : "large") +
                             " disk (a tracer needs N_S >= 1)");
  }
  return {NS, N - NS};
}

}  // namespace granmix
