#pragma once
// Theory-only temperatures of two coexisting phases (docs/coexistence.md §4): the
// fluid at phi_liq with a fluid chi model and the S1 crystal at phi_sol with an S1
// chi model, each solved for its own steady state (docs/kinetic-theory.md Eq. 14).
#include <string>

#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/mixture.hpp"
#include "granmix/theory/steady_state.hpp"

namespace granmix::theory {

struct PhaseTemperatures {
  double phi = 0;
  ContactValues chi;
  double T_S = 0, T_L = 0, T = 0;  // T = x_S T_S + x_L T_L
  std::string chi_model;           // name of the model that gave chi
  std::string chi_warning;         // ContactValueModel::caveat there ("" where it was validated)
};

struct CoexistencePrediction {
  PhaseTemperatures liquid, crystal;
  double difference = 0;  // T_crystal - T_liquid
  std::string hotter;     // hotter_phase(difference, 0)
};

// The steady state at one phi with chi from `model`. Throws ParameterError outside
// the model's range and granmix::NoSolution if there is no steady state.
PhaseTemperatures phase_temperatures(const Mixture& mixture, const Restitution& restitution, const Driving& driving,
                                     double phi, const ContactValueModel& model, const SolverOptions& options = {});

// Throws ParameterError("coexistence", ...) unless 0 < phi_liq < phi_sol < 1.
CoexistencePrediction predict_coexistence(const Mixture& mixture, const Restitution& restitution,
                                          const Driving& driving, double phi_liq, double phi_sol,
                                          const ContactValueModel& fluid, const ContactValueModel& s1,
                                          const SolverOptions& options = {});

// The one rule for naming the hotter phase: "crystal" if difference > 2 error,
// "liquid" if difference < -2 error, else "equal within errors".
std::string hotter_phase(double difference, double error);

}  // namespace granmix::theory
