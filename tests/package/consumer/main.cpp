// Solves one steady state through the installed granmix::theory and checks the
// alpha = 1 limit (T_S = T_L = T_b), which needs no reference numbers.
#include <granmix/theory/contact_values.hpp>
#include <granmix/theory/steady_state.hpp>
#include <granmix/theory/version.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace granmix::theory;
  Mixture mixture;  // seed parameters
  const auto chi = make_jenkins_mancini_chi()->evaluate(mixture, 0.5);
  const EnergyBalance elastic(mixture, 0.5, Restitution::uniform(1.0), Driving{DrivingModel::langevin, 1.0, 25.0}, chi);
  const auto s = steady_state_temperatures(elastic);
  std::printf("granmix %s (%s): %s\n", granmix::version(), granmix::git_revision(), s.BriefReport().c_str());
  const bool ok = s.converged && std::abs(s.T_S() - 25.0) < 1e-10 && std::abs(s.T_L() - 25.0) < 1e-10;
  const EnergyBalance inelastic(mixture, 0.5, Restitution::uniform(0.94), Driving{}, chi);
  SolverOptions kinsol;
  kinsol.solver = SolverKind::kinsol;
  const auto t = steady_state_temperatures(inelastic, kinsol);
  std::printf("%s\n", t.BriefReport().c_str());
  return ok && t.converged && t.T_L() < 25.0 ? 0 : 1;
}
