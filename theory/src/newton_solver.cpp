// Damped Newton in the temperatures themselves, with the analytic Jacobian
// (docs Eqs. 14-15, 17): the fast path of granmix. Residual and Jacobian come
// from one fused evaluation; positivity is kept by never letting a step shrink
// a temperature by more than a factor 5; a backtracking line search on
// max_i |F_i| guards far starts; near the root a full step is checked with the
// residual alone.
#include <Eigen/Dense>
#include <cmath>

#include "steady_state_internal.hpp"

namespace granmix::theory::detail {
namespace {

// Relative Newton step below which the iteration is quadratically convergent
// for Eq. (14): the next error is ~ step^2, far below any tolerance.
constexpr double kQuadraticRegime = 1e-6;

using RowMajor2d = Eigen::Matrix<double, 2, 2, Eigen::RowMajor>;

class NewtonSolver final : public SteadyStateSolver {
 public:
  SolverKind kind() const override { return SolverKind::newton; }

  SteadyStateSummary solve(const EnergyBalance& balance, const SolverOptions& options) override {
    SteadyStateSummary summary;
    summary.solver = SolverKind::newton;
    const double inv_scale = 1.0 / balance.input_scale();
    const double tolerance = options.residual_tolerance / inv_scale;  // on |F_i| itself
    const Temperatures T0 = starting_point(balance, options);
    Temperatures T = T0, F{};
    Jacobian2 J{};
    balance.evaluate(T, F, &J);
    int evaluations = 1, iterations = 0;
    double norm = std::max(std::abs(F[0]), std::abs(F[1]));
    const char* outcome = nullptr;  // set on success
    std::string failure;
    Termination stopped = Termination::failure;  // when outcome stays null
    while (true) {
      if (norm <= tolerance) {
        outcome = "converged";
        break;
      }
      if (iterations >= options.max_iterations) {
        failure = "maximum number of iterations reached";
        stopped = Termination::no_convergence;
        break;
      }
      const Eigen::Map<const RowMajor2d> Jm(&J[0][0]);
      const double det = Jm.determinant();
      if (!(std::abs(det) > 0.0) || !std::isfinite(det)) {
        failure = "singular Jacobian";
        break;
      }
      const Eigen::Vector2d step = -(Jm.inverse() * Eigen::Vector2d(F[0], F[1]));  // closed-form 2x2 inverse
      ++iterations;
      const auto step_below = [&](double c) { return std::abs(step[0]) < c * T[0] && std::abs(step[1]) < c * T[1]; };
      if (step_below(kQuadraticRegime)) {
        // The full step lands within ~(1e-6)^2 of the root: check the residual
        // alone, and pay for a Jacobian only if the tolerance is not met yet.
        const Temperatures T_next{T[0] + step[0], T[1] + step[1]};
        Temperatures F_next{};
        balance.evaluate(T_next, F_next, nullptr);
        ++evaluations;
        const double norm_next = std::max(std::abs(F_next[0]), std::abs(F_next[1]));
        if (norm_next <= tolerance || step_below(options.step_tolerance)) {
          T = T_next;
          F = F_next;
          norm = norm_next;
          outcome = norm_next <= tolerance ? "converged" : "step converged";
          break;
        }
      }
      // Keep T_i > 0: never shrink a temperature by more than 5x or grow it by more than 5x.
      double lambda = 1.0;
      for (int i = 0; i < 2; ++i) {
        if (step[i] < -0.8 * T[i]) lambda = std::min(lambda, -0.8 * T[i] / step[i]);
        if (step[i] > 4.0 * T[i]) lambda = std::min(lambda, 4.0 * T[i] / step[i]);
      }
      Temperatures T_new{}, F_new{};
      Jacobian2 J_new{};
      double norm_new = 0.0;
      for (int halvings = 0;; ++halvings) {
        T_new = {T[0] + lambda * step[0], T[1] + lambda * step[1]};
        balance.evaluate(T_new, F_new, &J_new);
        ++evaluations;
        norm_new = std::max(std::abs(F_new[0]), std::abs(F_new[1]));
        if (norm_new < norm || norm_new <= tolerance || halvings >= 40) break;
        lambda *= 0.5;
      }
      // Judged on the undamped Newton step: a heavily backtracked step is small
      // because the line search shrank it, not because the iteration converged.
      const bool tiny = step_below(options.step_tolerance);
      if (!(norm_new < norm) && !(norm_new <= tolerance)) {
        // No decrease along the Newton direction: at round-off level that is
        // convergence, otherwise a genuine failure.
        if (tiny || norm <= 1e3 * tolerance) outcome = "step converged";  // round-off floor, as GSL/KINSOL
        else failure = "line search failed to reduce the residual";
        break;
      }
      T = T_new;
      F = F_new;
      J = J_new;
      norm = norm_new;
      if (tiny) {
        outcome = "step converged";
        break;
      }
    }
    summary.termination = outcome != nullptr ? Termination::converged : stopped;
    if (outcome) summary.message = outcome;  // short literals: no allocation on the hot path
    else summary.message = std::move(failure);
    summary.iterations = iterations;
    summary.residual_evaluations = evaluations;
    finish_summary(summary, balance, T, T0, &F);
    return summary;
  }
};

}  // namespace

std::unique_ptr<SteadyStateSolver> make_newton_solver() { return std::make_unique<NewtonSolver>(); }

}  // namespace granmix::theory::detail
