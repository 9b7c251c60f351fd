#include "granmix/theory/steady_state.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "granmix/core/errors.hpp"
#include "steady_state_internal.hpp"

namespace granmix::theory {

std::string to_string(SolverKind kind) {
  switch (kind) {
    case SolverKind::newton: return "newton";
    case SolverKind::gsl: return "gsl";
    case SolverKind::kinsol: return "kinsol";
  }
  return "?";
}

SolverKind parse_solver_kind(const std::string& name) {
  if (name == "newton") return SolverKind::newton;
  if (name == "gsl") return SolverKind::gsl;
  if (name == "kinsol") return SolverKind::kinsol;
  throw ParameterError("solver", name, "{newton, gsl, kinsol}");
}

void SolverOptions::validate() const {
  if (max_iterations < 1) throw ParameterError("max_iterations", std::to_string(max_iterations), "[1, inf)");
  require_parameter(residual_tolerance > 0.0, "residual_tolerance", residual_tolerance, "(0, inf)");
  require_parameter(step_tolerance > 0.0, "step_tolerance", step_tolerance, "(0, inf)");
  if (initial_guess)
    for (double T : *initial_guess) require_parameter(T > 0.0, "initial_guess", T, "(0, inf)");
}

bool SolverOptions::IsValid(std::string* error) const { return is_valid(*this, error); }

std::string SteadyStateSummary::BriefReport() const {
  std::ostringstream out;
  out.precision(12);
  out << "granmix steady state (" << to_string(solver) << "): "
      << report_word(termination) << ", T_S = " << T_S() << ", T_L = " << T_L()
      << ", iterations = " << iterations << ", residual = " << residual_norm;
  if (!message.empty()) out << " (" << message << ")";
  return out.str();
}

namespace detail {

void finish_summary(SteadyStateSummary& summary, const EnergyBalance& balance, Temperatures T,
                    const Temperatures& start, const Temperatures* residual) {
  const auto representable = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!representable(T[0]) || !representable(T[1])) {
    summary.termination = Termination::failure;
    summary.message += summary.message.empty() ? "" : "; ";
    summary.message += "iterate left the representable range, reporting the starting point";
    T = start;
    residual = nullptr;
  }
  Temperatures F{};
  if (residual) F = *residual;
  else balance.evaluate(T, F, nullptr);
  summary.temperatures = T;
  summary.residual_norm = std::max(std::abs(F[0]), std::abs(F[1])) / balance.input_scale();
  const Mixture& m = balance.mixture();
  summary.mean_temperature = m.number_fraction(kSmall) * T[kSmall] + m.number_fraction(kLarge) * T[kLarge];
  if (!std::isfinite(summary.residual_norm) || !std::isfinite(summary.mean_temperature)) {
    summary.termination = Termination::failure;
    summary.message = "non-finite residual";
  }
}

Temperatures starting_point(const EnergyBalance& balance, const SolverOptions& options) {
  if (options.initial_guess) return *options.initial_guess;
  const double T = balance.equal_temperature_guess();
  return {T, T};
}

}  // namespace detail

std::unique_ptr<SteadyStateSolver> make_steady_state_solver(SolverKind kind) {
  switch (kind) {
    case SolverKind::newton: return detail::make_newton_solver();
    case SolverKind::gsl: return detail::make_gsl_solver();
    case SolverKind::kinsol: return detail::make_kinsol_solver();
  }
  throw std::logic_error("unknown solver kind");
}

SteadyStateSummary steady_state_temperatures(const EnergyBalance& balance, const SolverOptions& options) {
  options.validate();
  std::string why;
  if (!balance.has_steady_state(&why)) throw NoSolution(why);
  return make_steady_state_solver(options.solver)->solve(balance, options);
}

}  // namespace granmix::theory
