// GSL multiroot hybridsj (scaled Powell hybrid with the analytic Jacobian)
// on the log-variable residual of Eq. (17).
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multiroots.h>

#include <cmath>
#include <string>

#include "steady_state_internal.hpp"

namespace granmix::theory::detail {
namespace {

int gsl_f(const gsl_vector* x, void* params, gsl_vector* f) {
  const auto* r = static_cast<const LogResidual*>(params);
  const double u[2] = {gsl_vector_get(x, 0), gsl_vector_get(x, 1)};
  double G[2];
  r->residual(u, G);
  if (!std::isfinite(G[0]) || !std::isfinite(G[1])) return GSL_EBADFUNC;
  gsl_vector_set(f, 0, G[0]);
  gsl_vector_set(f, 1, G[1]);
  return GSL_SUCCESS;
}

int gsl_df(const gsl_vector* x, void* params, gsl_matrix* J) {
  const auto* r = static_cast<const LogResidual*>(params);
  const double u[2] = {gsl_vector_get(x, 0), gsl_vector_get(x, 1)};
  double Jraw[2][2];
  r->jacobian(u, Jraw);
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) gsl_matrix_set(J, i, k, Jraw[i][k]);
  return GSL_SUCCESS;
}

int gsl_fdf(const gsl_vector* x, void* params, gsl_vector* f, gsl_matrix* J) {
  const int status = gsl_f(x, params, f);
  return status != GSL_SUCCESS ? status : gsl_df(x, params, J);
}

class GslSolver final : public SteadyStateSolver {
 public:
  GslSolver()
      : solver_(gsl_multiroot_fdfsolver_alloc(gsl_multiroot_fdfsolver_hybridsj, 2)),
        x_(gsl_vector_alloc(2)) {
    // granmix reports failures in its summary; GSL must not abort the process.
    gsl_set_error_handler_off();
  }
  ~GslSolver() override {
    gsl_vector_free(x_);
    gsl_multiroot_fdfsolver_free(solver_);
  }
  GslSolver(const GslSolver&) = delete;
  GslSolver& operator=(const GslSolver&) = delete;

  SolverKind kind() const override { return SolverKind::gsl; }

  SteadyStateSummary solve(const EnergyBalance& balance, const SolverOptions& options) override {
    SteadyStateSummary summary;
    summary.solver = SolverKind::gsl;
    LogResidual r(balance);
    gsl_multiroot_function_fdf fdf{&gsl_f, &gsl_df, &gsl_fdf, 2, &r};
    const Temperatures T0 = starting_point(balance, options);
    gsl_vector_set(x_, 0, std::log(T0[0]));
    gsl_vector_set(x_, 1, std::log(T0[1]));
    double u[2] = {std::log(T0[0]), std::log(T0[1])};
    int status = gsl_multiroot_fdfsolver_set(solver_, &fdf, x_);
    if (status != GSL_SUCCESS) {
      summary.message = std::string("GSL could not start: ") + gsl_strerror(status);
      finish_summary(summary, balance, from_logs(u), T0);
      return summary;
    }
    summary.residual_evaluations = 1;
    if (gsl_multiroot_test_residual(solver_->f, options.residual_tolerance) == GSL_SUCCESS) {
      summary.termination = Termination::converged;
      summary.message = "residual below tolerance";
    }
    while (!summary.converged() && summary.iterations < options.max_iterations) {
      status = gsl_multiroot_fdfsolver_iterate(solver_);
      ++summary.iterations;
      ++summary.residual_evaluations;
      if (gsl_multiroot_test_residual(solver_->f, options.residual_tolerance) == GSL_SUCCESS) {
        summary.termination = Termination::converged;
        summary.message = "residual below tolerance";
        break;
      }
      if (gsl_multiroot_test_delta(solver_->dx, solver_->x, options.step_tolerance, 0.0) == GSL_SUCCESS &&
          status == GSL_SUCCESS) {
        summary.termination = Termination::converged;
        summary.message = "step below tolerance";
        break;
      }
      if (status != GSL_SUCCESS) {
        // GSL_ENOPROG / GSL_ENOPROGJ: no progress. At round-off level that is
        // convergence; further away it is a failure.
        const double G[2] = {gsl_vector_get(solver_->f, 0), gsl_vector_get(solver_->f, 1)};
        if (max_abs(G) <= 1e3 * options.residual_tolerance) {
          summary.termination = Termination::converged;
          summary.message = std::string("stalled at round-off: ") + gsl_strerror(status);
        } else {
          summary.message = std::string("GSL hybridsj: ") + gsl_strerror(status);
        }
        break;
      }
    }
    if (!summary.converged() && summary.message.empty()) {
      summary.message = "maximum number of iterations reached";
      summary.termination = Termination::no_convergence;
    }
    u[0] = gsl_vector_get(solver_->x, 0);
    u[1] = gsl_vector_get(solver_->x, 1);
    finish_summary(summary, balance, from_logs(u), T0);
    return summary;
  }

 private:
  gsl_multiroot_fdfsolver* solver_;
  gsl_vector* x_;
};

}  // namespace

std::unique_ptr<SteadyStateSolver> make_gsl_solver() { return std::make_unique<GslSolver>(); }

}  // namespace granmix::theory::detail
