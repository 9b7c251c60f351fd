#include "granmix/theory/coexistence.hpp"

#include <cmath>
#include <stdexcept>

#include "granmix/theory/energy_balance.hpp"
#include "granmix/core/errors.hpp"

namespace granmix::theory {

PhaseTemperatures phase_temperatures(const Mixture& mixture, const Restitution& restitution, const Driving& driving,
                                     double phi, const ContactValueModel& model, const SolverOptions& options) {
  PhaseTemperatures p;
  p.phi = phi;
  p.chi = model.evaluate(mixture, phi);
  p.chi_warning = model.caveat(mixture, phi);
  p.chi_model = model.name();
  const EnergyBalance balance(mixture, phi, restitution, driving, p.chi);
  std::string reason;
  if (!balance.has_steady_state(&reason)) throw NoSolution(reason);
  const SteadyStateSummary s = steady_state_temperatures(balance, options);
  if (!s.converged()) throw NoSolution("no steady state found at phi = " + format_number(phi) + ": " + s.BriefReport());
  p.T_S = s.T_S();
  p.T_L = s.T_L();
  p.T = s.mean_temperature;
  return p;
}

CoexistencePrediction predict_coexistence(const Mixture& mixture, const Restitution& restitution,
                                          const Driving& driving, double phi_liq, double phi_sol,
                                          const ContactValueModel& fluid, const ContactValueModel& s1,
                                          const SolverOptions& options) {
  if (!(phi_liq > 0 && phi_liq < phi_sol && phi_sol < 1))
    throw ParameterError("coexistence", format_number(phi_liq) + "," + format_number(phi_sol),
                         "phi_liq,phi_sol with 0 < phi_liq < phi_sol < 1");
  check_chi_origin(fluid, mixture, restitution, driving);
  check_chi_origin(s1, mixture, restitution, driving);
  CoexistencePrediction c;
  c.liquid = phase_temperatures(mixture, restitution, driving, phi_liq, fluid, options);
  c.crystal = phase_temperatures(mixture, restitution, driving, phi_sol, s1, options);
  c.difference = c.crystal.T - c.liquid.T;
  c.hotter = hotter_phase(c.difference, 0.0);
  return c;
}

std::string hotter_phase(double difference, double error) {
  if (std::abs(difference) <= 2.0 * error) return "equal within errors";
  return difference > 0 ? "crystal" : "liquid";
}

}  // namespace granmix::theory
