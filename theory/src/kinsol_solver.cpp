// SUNDIALS KINSOL (Newton with line search, dense direct linear solver,
// analytic Jacobian) on the log-variable residual of Eq. (17).
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "steady_state_internal.hpp"

namespace granmix::theory::detail {
namespace {

int kinsol_f(N_Vector x, N_Vector f, void* user_data) {
  const auto* r = static_cast<const LogResidual*>(user_data);
  const sunrealtype* u = N_VGetArrayPointer(x);
  sunrealtype* G = N_VGetArrayPointer(f);
  r->residual(u, G);
  return (std::isfinite(G[0]) && std::isfinite(G[1])) ? 0 : 1;  // > 0: recoverable
}

int kinsol_jac(N_Vector x, N_Vector, SUNMatrix J, void* user_data, N_Vector, N_Vector) {
  const auto* r = static_cast<const LogResidual*>(user_data);
  double Jraw[2][2];
  r->jacobian(N_VGetArrayPointer(x), Jraw);
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) SM_ELEMENT_D(J, i, k) = Jraw[i][k];
  return 0;
}

class KinsolSolver final : public SteadyStateSolver {
 public:
  KinsolSolver() {
    if (SUNContext_Create(nullptr, &ctx_) != 0) throw std::runtime_error("SUNContext_Create failed");
    u_ = N_VNew_Serial(2, ctx_);
    scale_ = N_VNew_Serial(2, ctx_);
    N_VConst(1.0, scale_);
    J_ = SUNDenseMatrix(2, 2, ctx_);
    ls_ = SUNLinSol_Dense(u_, J_, ctx_);
    mem_ = KINCreate(ctx_);
    if (!u_ || !scale_ || !J_ || !ls_ || !mem_) throw std::runtime_error("KINSOL allocation failed");
    N_VConst(0.0, u_);
    KINInit(mem_, &kinsol_f, u_);
    KINSetLinearSolver(mem_, ls_, J_);
    KINSetJacFn(mem_, &kinsol_jac);
    KINSetPrintLevel(mem_, 0);
    KINSetErrHandlerFn(mem_, [](int, const char*, const char*, char*, void*) {}, nullptr);
    KINSetMaxSetupCalls(mem_, 1);  // fresh Jacobian every iteration: plain Newton
  }
  ~KinsolSolver() override {
    KINFree(&mem_);
    SUNLinSolFree(ls_);
    SUNMatDestroy(J_);
    N_VDestroy(scale_);
    N_VDestroy(u_);
    SUNContext_Free(&ctx_);
  }
  KinsolSolver(const KinsolSolver&) = delete;
  KinsolSolver& operator=(const KinsolSolver&) = delete;

  SolverKind kind() const override { return SolverKind::kinsol; }

  SteadyStateSummary solve(const EnergyBalance& balance, const SolverOptions& options) override {
    SteadyStateSummary summary;
    summary.solver = SolverKind::kinsol;
    LogResidual r(balance);
    const Temperatures T0 = starting_point(balance, options);
    sunrealtype* u = N_VGetArrayPointer(u_);
    u[0] = std::log(T0[0]);
    u[1] = std::log(T0[1]);
    KINSetUserData(mem_, &r);
    KINSetNumMaxIters(mem_, options.max_iterations);
    KINSetFuncNormTol(mem_, options.residual_tolerance);
    KINSetScaledStepTol(mem_, options.step_tolerance);
    const int flag = KINSol(mem_, u_, KIN_LINESEARCH, scale_, scale_);
    long iterations = 0, evaluations = 0;
    KINGetNumNonlinSolvIters(mem_, &iterations);
    KINGetNumFuncEvals(mem_, &evaluations);
    summary.iterations = static_cast<int>(iterations);
    summary.residual_evaluations = static_cast<int>(evaluations);
    switch (flag) {
      case KIN_SUCCESS:
        summary.termination = Termination::converged;
        summary.message = "residual below tolerance";
        break;
      case KIN_INITIAL_GUESS_OK:
        summary.termination = Termination::converged;
        summary.message = "initial guess satisfies the tolerance";
        break;
      case KIN_STEP_LT_STPTOL:
        summary.termination = Termination::converged;
        summary.message = "step below tolerance";
        break;
      default:
      {
        summary.termination = flag == KIN_MAXITER_REACHED ? Termination::no_convergence : Termination::failure;
        char* name = KINGetReturnFlagName(flag);  // malloc'd by SUNDIALS
        summary.message = std::string("KINSOL: ") + (name ? name : "unknown failure");
        std::free(name);
      }
    }
    finish_summary(summary, balance, from_logs(u), T0);
    // KIN_STEP_LT_STPTOL can also mean a stall far from a root: check the residual.
    if (summary.converged() && flag == KIN_STEP_LT_STPTOL &&
        summary.residual_norm > 1e3 * options.residual_tolerance) {
      summary.termination = Termination::failure;
      summary.message = "KINSOL stalled: step below tolerance with a large residual";
    }
    // A line search that cannot improve a residual already at the round-off floor
    // (weak baths against fast collisions make 2 gamma T_b a small scale) has converged;
    // the same rule as the GSL and Newton paths.
    if (!summary.converged() && flag == KIN_LINESEARCH_NONCONV &&
        summary.residual_norm <= 1e3 * options.residual_tolerance) {
      summary.termination = Termination::converged;
      summary.message = "stalled at round-off";
    }
    return summary;
  }

 private:
  SUNContext ctx_ = nullptr;
  N_Vector u_ = nullptr, scale_ = nullptr;
  SUNMatrix J_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  void* mem_ = nullptr;
};

}  // namespace

std::unique_ptr<SteadyStateSolver> make_kinsol_solver() { return std::make_unique<KinsolSolver>(); }

}  // namespace granmix::theory::detail
