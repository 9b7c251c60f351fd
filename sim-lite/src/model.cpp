#include "granmix/sim/model.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <algorithm>
#include <cstdlib>

namespace granmix::sim {
namespace {
std::string number(double v) {
  char buf[64];
  for (int p = 6; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}
}  // namespace

InvalidParameter::InvalidParameter(std::string parameter, const std::string& value, std::string allowed)
    : std::invalid_argument(parameter + " = " + value + " is outside the allowed range " + allowed),
      parameter_(std::move(parameter)) {}
InvalidParameter::InvalidParameter(std::string parameter, double value, std::string allowed)
    : InvalidParameter(std::move(parameter), number(value), std::move(allowed)) {}

void ModelParameters::validate() const {
  auto finite = [](const char* name, double v) {
    if (!std::isfinite(v)) throw InvalidParameter(name, v, "(finite numbers only)");
  };
  finite("q", size_ratio);
  if (!(size_ratio > 0 && size_ratio <= 1)) throw InvalidParameter("q", size_ratio, "(0, 1]");
  if (mass_ratio && !(*mass_ratio > 0 && std::isfinite(*mass_ratio)))
    throw InvalidParameter("mass-ratio", *mass_ratio, "(0, inf)");
  if (sigma_LS && additive) throw InvalidParameter("sigma-ls", *sigma_LS, "(not together with --additive)");
  if (sigma_LS && !(*sigma_LS >= size_ratio && *sigma_LS <= 1.0))
    throw InvalidParameter("sigma-ls", *sigma_LS, "[q, 1] = [" + number(size_ratio) + ", 1]");
  const bool uniform = alpha[0] == alpha[1] && alpha[1] == alpha[2];
  const char* names[] = {"alpha-ss", "alpha-ls", "alpha-ll"};
  for (int k = 0; k < 3; ++k)
    if (!(alpha[k] > 0 && alpha[k] <= 1)) throw InvalidParameter(uniform ? "alpha" : names[k], alpha[k], "(0, 1]");
  finite("gamma", gamma);
  if (!(gamma >= 0)) throw InvalidParameter("gamma", gamma, "[0, inf)");
  finite("Tb", bath_temperature);
  if (!(bath_temperature > 0)) throw InvalidParameter("Tb", bath_temperature, "(0, inf)");
  // Velocities ~ sqrt(T/m): beyond these their fourth powers (kurtosis) under- or overflow.
  if (!(bath_temperature >= 1e-100 && bath_temperature <= 1e100))
    throw InvalidParameter("Tb", bath_temperature, "[1e-100, 1e100] for the sampler (units of epsilon)");
  finite("dt", bath_interval);
  if (!(bath_interval > 0)) throw InvalidParameter("dt", bath_interval, "(0, inf)");
  if (!(elastic_threshold >= 0 && elastic_threshold < 1))
    throw InvalidParameter("elastic-threshold", elastic_threshold, "[0, 1)");
}

double ModelParameters::contact_distance(int a, int b) const {
  if (a == b) return diameter(a);
  if (sigma_LS) return *sigma_LS;
  return additive ? 0.5 * (size_ratio + 1.0) : std::sqrt(size_ratio);
}

double ModelParameters::max_contact_distance() const {
  return std::max({contact_distance(0, 0), contact_distance(0, 1), contact_distance(1, 1)});
}

std::size_t Configuration::count(int s) const {
  std::size_t n = 0;
  for (auto v : species) n += (v == s);
  return n;
}

double Configuration::area_fraction(const ModelParameters& model) const {
  double covered = 0;
  for (auto s : species) covered += 0.25 * std::numbers::pi * model.diameter(s) * model.diameter(s);
  return covered / (Lx * Ly);
}

}  // namespace granmix::sim
