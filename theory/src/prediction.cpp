#include "granmix/theory/prediction.hpp"

#include <sstream>

#include "granmix/core/errors.hpp"

namespace granmix::theory {

void PredictionOptions::validate() const { solver.validate(); }
bool PredictionOptions::IsValid(std::string* error) const { return is_valid(*this, error); }

Termination PredictedPoint::termination() const {
  if (!maxwellian.converged()) return maxwellian.termination;
  return sonine ? sonine->termination : maxwellian.termination;
}
Temperatures PredictedPoint::temperatures() const { return sonine ? sonine->temperatures : maxwellian.temperatures; }
double PredictedPoint::T() const { return sonine ? sonine->mean_temperature : maxwellian.mean_temperature; }

std::string PredictedPoint::BriefReport() const {
  std::ostringstream out;
  out.precision(10);
  out << "phi = " << phi << ": " << report_word(termination()) << ", T_S = " << T_S() << ", T_L = " << T_L()
      << " (" << (sonine ? "Sonine" : "Maxwellian") << "; chi = " << chi.SS << ", " << chi.LS << ", " << chi.LL << ")";
  return out.str();
}

std::string Prediction::BriefReport() const {
  std::ostringstream out;
  out << "granmix prediction: " << report_word(termination) << ", " << points.size() << " points, chi model "
      << chi_model;
  if (failed_point) out << "; first failure " << points[*failed_point].BriefReport();
  const auto warned = std::count_if(points.begin(), points.end(), [](const PredictedPoint& p) { return !p.chi_warning.empty(); });
  if (warned > 0) out << "; " << warned << " point(s) where the chi model was not validated (chi_warning)";
  return out.str();
}

namespace {
// Eqs. 9, 38, 39 at the predicted temperatures (with the Sonine moments, Eq. 32, when computed).
void fill_outputs(const EnergyBalance& balance, PredictedPoint& p) {
  const Temperatures T = p.temperatures();
  std::optional<SonineBalance> sonine_balance;
  if (p.sonine) sonine_balance.emplace(balance);
  for (int i = 0; i < 2; ++i) {
    double total_loss = 0.0;
    for (int j = 0; j < 2; ++j) {
      const double omega = sonine_balance ? sonine_balance->collision_frequency(i, j, T, p.sonine->cumulants)
                                          : balance.collision_frequency(i, j, T);
      const double loss = sonine_balance ? sonine_balance->collisional_loss_rate(i, j, T, p.sonine->cumulants)
                                         : balance.collisional_loss_rate(i, j, T);
      p.collision_frequency[i][j] = omega;
      p.energy_loss_per_collision[i][j] = omega > 0.0 ? loss / omega : 0.0;
      total_loss += loss;
    }
    p.cooling_rate[i] = total_loss / T[i];
  }
  p.compressibility_factor = balance.compressibility_factor(T);
}
}  // namespace

Prediction predict_temperatures(const Mixture& mixture, const Restitution& restitution, const Driving& driving,
                                const std::vector<double>& area_fractions, const ContactValueModel& chi,
                                const PredictionOptions& options) {
  options.validate();
  check_chi_origin(chi, mixture, restitution, driving);
  Prediction out;
  out.chi_model = chi.name();
  out.chi_validity = chi.validity();
  out.sonine = options.sonine;
  out.points.reserve(area_fractions.size());
  auto solver = make_steady_state_solver(options.solver.solver);
  std::string reason;
  for (double phi : area_fractions) {
    PredictedPoint p;
    p.phi = phi;
    p.chi = chi.evaluate(mixture, phi);
    p.chi_warning = chi.caveat(mixture, phi);
    const EnergyBalance balance(mixture, phi, restitution, driving, p.chi);
    if (!balance.has_steady_state(&reason)) throw NoSolution(reason);
    p.maxwellian = solver->solve(balance, options.solver);
    if (options.sonine && p.maxwellian.converged()) {
      SolverOptions sonine_options = options.solver;
      sonine_options.initial_guess = p.maxwellian.temperatures;
      p.sonine = sonine_steady_state(balance, sonine_options);
    }
    if (p.converged()) fill_outputs(balance, p);
    else if (!out.failed_point) {
      out.failed_point = out.points.size();
      out.termination = p.termination();
    }
    out.points.push_back(std::move(p));
    if (out.failed_point && options.stop_at_first_failure) break;
  }
  return out;
}

}  // namespace granmix::theory
