#pragma once
// Steady state of Eq. (14): F_i(T_S, T_L) = 0 (docs/kinetic-theory.md §4).
// Three interchangeable solvers behind one interface; all work in the
// logarithms u_i = ln T_i (positivity by construction) on the dimensionless
// residual F_i / (2 gamma T_b), Eq. (17).
#include <memory>
#include <optional>
#include <string>

#include "granmix/core/termination.hpp"
#include "granmix/theory/energy_balance.hpp"

namespace granmix::theory {

enum class SolverKind {
  newton,  // damped Newton, analytic Jacobian, Eigen (fast path)
  gsl,     // GSL multiroot hybridsj with the analytic Jacobian
  kinsol,  // SUNDIALS KINSOL, dense direct linear solver, line search
};

std::string to_string(SolverKind kind);
// Parses "newton" | "gsl" | "kinsol"; throws ParameterError("solver", ...).
SolverKind parse_solver_kind(const std::string& name);

struct SolverOptions {
  SolverKind solver = SolverKind::newton;
  int max_iterations = 100;
  // Converged when max_i |F_i| / (2 gamma T_b) <= residual_tolerance ...
  double residual_tolerance = 1e-13;
  // ... or the last step changed every ln T_i by at most step_tolerance.
  double step_tolerance = 1e-13;
  // Starting point; default: the equal-temperature guess of Eq. (16).
  std::optional<Temperatures> initial_guess;

  void validate() const;  // throws granmix::ParameterError

  bool IsValid(std::string* error) const;
};

struct SteadyStateSummary {
  SolverKind solver = SolverKind::newton;
  Termination termination = Termination::failure;  // granmix/core/termination.hpp
  Temperatures temperatures{};  // {T_S, T_L}; finite and positive even on failure (last representable iterate)
  double mean_temperature = 0;  // T = x_S T_S + x_L T_L
  int iterations = 0;
  int residual_evaluations = 0;
  double residual_norm = 0;     // max_i |F_i| / (2 gamma T_b) at the returned point
  std::string message;          // why it stopped (the failure reason when !converged)

  double T_S() const { return temperatures[kSmall]; }
  double T_L() const { return temperatures[kLarge]; }
  bool converged() const { return termination == Termination::converged; }
  std::string BriefReport() const;
};

// A reusable solver (GSL and KINSOL keep their workspaces between solves).
class SteadyStateSolver {
 public:
  virtual ~SteadyStateSolver() = default;
  virtual SolverKind kind() const = 0;
  // Never throws for a non-convergent problem: reports it in the summary.
  virtual SteadyStateSummary solve(const EnergyBalance& balance, const SolverOptions& options) = 0;
};

std::unique_ptr<SteadyStateSolver> make_steady_state_solver(SolverKind kind);

// Convenience: one solve with options.solver. Throws ParameterError for invalid
// options and granmix::NoSolution when no steady state exists (gamma = 0, ...).
SteadyStateSummary steady_state_temperatures(const EnergyBalance& balance,
                                             const SolverOptions& options = {});

}  // namespace granmix::theory
