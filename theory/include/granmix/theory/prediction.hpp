#pragma once
// T_S, T_L over a list of area fractions: what `granmix predict` computes, as a library call
// (Python: granmix.predict over a NumPy array of phi). Per point: chi_ij from a contact-value
// model, the Maxwellian steady state (docs/kinetic-theory.md Eq. 14), optionally the first
// Sonine correction (Eqs. 34-35), and the numbers one compares with a simulation at the
// predicted temperatures: Z (Eq. 38), collision frequencies (Eq. 9), energy lost per collision
// and cooling rates (Eq. 39).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "granmix/core/termination.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/energy_balance.hpp"
#include "granmix/theory/sonine.hpp"
#include "granmix/theory/steady_state.hpp"

namespace granmix::theory {

struct PredictionOptions {
  SolverOptions solver;  // the Maxwellian solve (and the Sonine one's tolerances)
  bool sonine = false;   // add the first Sonine correction; T_S, T_L are then the Sonine values
  // Stop after the first point without convergence (the CLI reports it and exits); false: solve
  // every point and flag the failures.
  bool stop_at_first_failure = false;
  void validate() const;  // throws ParameterError
  bool IsValid(std::string* error) const;
};

struct PredictedPoint {
  double phi = 0.0;
  ContactValues chi{};
  std::string chi_warning;  // ContactValueModel::caveat at phi ("" where the model was validated)
  SteadyStateSummary maxwellian;         // the zeroth order (Eq. 14)
  std::optional<SonineSummary> sonine;   // with PredictionOptions::sonine
  // At the predicted temperatures (Sonine's with sonine): by ordered pair [i][j].
  double compressibility_factor = 0.0;                       // Z, Eq. 38
  std::array<std::array<double, 2>, 2> collision_frequency{};  // omega_ij, Eq. 9
  std::array<std::array<double, 2>, 2> energy_loss_per_collision{};
  std::array<double, 2> cooling_rate{};  // sum_j Gamma_ij / T_i, Eq. 39

  Termination termination() const;  // of the solve that gives T_S, T_L
  bool converged() const { return termination() == Termination::converged; }
  Temperatures temperatures() const;  // {T_S, T_L}: Sonine's when computed, else Maxwellian
  double T_S() const { return temperatures()[kSmall]; }
  double T_L() const { return temperatures()[kLarge]; }
  double T() const;  // x_S T_S + x_L T_L
  std::string BriefReport() const;
};

struct Prediction {
  std::vector<PredictedPoint> points;  // in the order of the phi given
  std::string chi_model;               // ContactValueModel::name()
  std::string chi_validity;            // ContactValueModel::validity()
  bool sonine = false;                 // PredictionOptions::sonine: points carry Sonine solves
  // converged when every point converged, else the first failure's (see failed_point).
  Termination termination = Termination::converged;
  std::optional<std::size_t> failed_point;  // index of the first point that did not converge
  bool converged() const { return termination == Termination::converged; }
  std::string BriefReport() const;
};

// Never throws for a point without convergence (it is reported in the point and in the
// Prediction); throws ParameterError for bad input (a phi outside the model's range, bad
// options) and NoSolution when the balance has no steady state at all (Eq. 14's bound).
Prediction predict_temperatures(const Mixture& mixture, const Restitution& restitution, const Driving& driving,
                                const std::vector<double>& area_fractions, const ContactValueModel& chi,
                                const PredictionOptions& options = {});

}  // namespace granmix::theory
