// Damped Newton on the log-variable residual, analytic Jacobian (Eq. 15, 17).
#include <Eigen/Dense>
#include <cmath>

#include "steady_state_internal.hpp"

namespace granmix::theory::detail {
namespace {

class NewtonSolver final : public SteadyStateSolver {
 public:
  SolverKind kind() const override { return SolverKind::newton; }

  SteadyStateSummary solve(const EnergyBalance& balance, const SolverOptions& options) override {
    SteadyStateSummary summary;
    summary.solver = SolverKind::newton;
    const LogResidual r(balance);
    const Temperatures T0 = starting_point(balance, options);
    Eigen::Vector2d u(std::log(T0[0]), std::log(T0[1]));
    Eigen::Vector2d G;
    r.residual(u.data(), G.data());
    ++summary.residual_evaluations;
    double norm = G.cwiseAbs().maxCoeff();
    for (int it = 0; it < options.max_iterations; ++it) {
      if (norm <= options.residual_tolerance) {
        summary.converged = true;
        summary.message = "residual below tolerance";
        break;
      }
      double Jraw[2][2];
      r.jacobian(u.data(), Jraw);
      Eigen::Matrix2d J;
      J << Jraw[0][0], Jraw[0][1], Jraw[1][0], Jraw[1][1];
      const double det = J.determinant();
      if (!(std::abs(det) > 0.0) || !std::isfinite(det)) {
        summary.message = "singular Jacobian";
        break;
      }
      Eigen::Vector2d step = -J.inverse() * G;  // closed-form 2x2 inverse in Eigen
      // Never change a temperature by more than a factor e^2 in one step.
      const double largest = step.cwiseAbs().maxCoeff();
      if (largest > 2.0) step *= 2.0 / largest;
      // Backtracking: halve the step until the residual decreases.
      double lambda = 1.0;
      Eigen::Vector2d u_new, G_new;
      double norm_new = 0.0;
      int halvings = 0;
      for (;; ++halvings) {
        u_new = u + lambda * step;
        r.residual(u_new.data(), G_new.data());
        ++summary.residual_evaluations;
        norm_new = G_new.cwiseAbs().maxCoeff();
        if (norm_new < norm || norm_new <= options.residual_tolerance || halvings >= 40) break;
        lambda *= 0.5;
      }
      ++summary.iterations;
      const double step_taken = lambda * step.cwiseAbs().maxCoeff();
      if (halvings >= 40 && !(norm_new < norm)) {
        // No decrease along the Newton direction: at round-off level this is
        // convergence, otherwise a genuine failure.
        if (step_taken <= options.step_tolerance) {
          summary.converged = true;
          summary.message = "step below tolerance";
        } else {
          summary.message = "line search failed to reduce the residual";
        }
        break;
      }
      u = u_new;
      G = G_new;
      norm = norm_new;
      if (step_taken <= options.step_tolerance) {
        summary.converged = true;
        summary.message = "step below tolerance";
        break;
      }
    }
    if (!summary.converged && summary.message.empty()) {
      if (norm <= options.residual_tolerance) {
        summary.converged = true;
        summary.message = "residual below tolerance";
      } else {
        summary.message = "maximum number of iterations reached";
      }
    }
    finish_summary(summary, balance, u.data(), T0);
    return summary;
  }
};

}  // namespace

std::unique_ptr<SteadyStateSolver> make_newton_solver() { return std::make_unique<NewtonSolver>(); }

}  // namespace granmix::theory::detail
