#include "granmix/sim/model.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <algorithm>
#include <cstdlib>

namespace granmix::sim {
granmix::Mixture ModelParameters::mixture() const {
  granmix::Mixture m;
  m.size_ratio = size_ratio;
  m.mass_ratio = mass_ratio;
  if (sigma_LS) {
    m.contact_rule = granmix::ContactRule::explicit_value;
    m.explicit_sigma_LS = *sigma_LS;
  } else {
    m.contact_rule = additive ? granmix::ContactRule::additive : granmix::ContactRule::geometric;
  }
  return m;
}

std::string to_string(KickSchedule schedule) {
  return schedule == KickSchedule::synchronous ? "synchronous" : "staggered";
}

KickSchedule parse_kick_schedule(const std::string& name, const std::string& parameter) {
  if (name == "staggered") return KickSchedule::staggered;
  if (name == "synchronous") return KickSchedule::synchronous;
  throw ParameterError(parameter, name, "staggered or synchronous (docs/sampler.md §3)");
}

void ModelParameters::validate() const {
  if (sigma_LS && additive) throw ParameterError("sigma-ls", *sigma_LS, "(not together with --additive)");
  mixture().validate();
  restitution().validate();
  driving().validate();
  // Velocities ~ sqrt(T/m): beyond these their fourth powers (kurtosis) under- or overflow.
  if (!(bath_temperature >= 1e-100 && bath_temperature <= 1e100))
    throw ParameterError("Tb", bath_temperature, "[1e-100, 1e100] for the sampler (units of epsilon)");
  // Below 1e-6 the kicks per particle are absurd (a denormal dt never ends).
  require_parameter(bath_interval >= 1e-6, "dt", bath_interval, "[1e-6, inf)");
  if (kick_schedule != KickSchedule::staggered && kick_schedule != KickSchedule::synchronous)
    throw ParameterError("kick-schedule", static_cast<double>(kick_schedule), "staggered (0) or synchronous (1)");
  require_parameter(elastic_threshold >= 0 && elastic_threshold < 1, "elastic-threshold", elastic_threshold, "[0, 1)");
  if (delta > 0 && gamma == 0 && alpha[0] == 1 && alpha[1] == 1 && alpha[2] == 1)
    throw ParameterError("delta", delta,
                         "(0 with alpha = 1 and gamma = 0: every collision injects energy and nothing removes it, the "
                         "temperatures grow without bound; give some alpha < 1 or a bath)");
}

void ModelParameters::check_bath_interval(bool allow_large) const {
  // The kicks discretise the bath: splitting them from dissipative collisions biases T by
  // O(gamma dt) (docs/sampler.md §3). Elastic collisions conserve what the bath equilibrates:
  // T_S = T_L = T_b for any dt, so nothing to refuse there.
  const bool dissipative = alpha[0] < 1 || alpha[1] < 1 || alpha[2] < 1 || delta > 0;
  if (dissipative && gamma * bath_interval > 0.01 && !allow_large)
    throw ParameterError("dt", bath_interval,
                         "(0, 0.01/gamma] = (0, " + format_number(0.01 / gamma) +
                             "]: gamma dt beyond 0.01 biases the bath (docs/sampler.md §3); pass --allow-large-dt "
                             "(Python: allow_large_dt=True) to run anyway");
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
