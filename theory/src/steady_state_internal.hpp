#pragma once
// Shared pieces of the three solvers: the log-variable residual (Eq. 17).
#include <cmath>

#include "granmix/theory/steady_state.hpp"

namespace granmix::theory::detail {

struct LogResidual {
  const EnergyBalance* balance;
  double inv_scale;  // 1 / (2 gamma T_b)

  explicit LogResidual(const EnergyBalance& b) : balance(&b), inv_scale(1.0 / b.input_scale()) {}

  Temperatures temperatures(const double* u) const { return {std::exp(u[0]), std::exp(u[1])}; }
  // G_i(u) = F_i(e^u) / (2 gamma T_b)
  void residual(const double* u, double* G) const {
    const Temperatures F = balance->time_derivative(temperatures(u));
    G[0] = F[0] * inv_scale;
    G[1] = F[1] * inv_scale;
  }
  // dG_i/du_k = dF_i/dT_k T_k / (2 gamma T_b)
  void jacobian(const double* u, double J[2][2]) const {
    const Temperatures T = temperatures(u);
    const Jacobian2 JF = balance->jacobian(T);
    for (int i = 0; i < 2; ++i)
      for (int k = 0; k < 2; ++k) J[i][k] = JF[i][k] * T[k] * inv_scale;
  }
};

inline double max_abs(const double* G) { return std::max(std::abs(G[0]), std::abs(G[1])); }

// Fills temperatures, residual and mean from the final temperatures T. If the
// iterate left the representable range (T = 0 or inf), the summary is marked
// failed and reports the starting point instead, so no caller sees 0, inf or NaN.
// `residual`, if given, is F(T) already computed by the caller.
void finish_summary(SteadyStateSummary& summary, const EnergyBalance& balance, Temperatures T,
                    const Temperatures& start, const Temperatures* residual = nullptr);
inline Temperatures from_logs(const double* u) { return {std::exp(u[0]), std::exp(u[1])}; }
Temperatures starting_point(const EnergyBalance& balance, const SolverOptions& options);

std::unique_ptr<SteadyStateSolver> make_newton_solver();
std::unique_ptr<SteadyStateSolver> make_gsl_solver();
std::unique_ptr<SteadyStateSolver> make_kinsol_solver();

}  // namespace granmix::theory::detail
