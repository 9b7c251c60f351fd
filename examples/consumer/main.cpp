// Solves one steady state through the installed granmix::theory and checks the
// alpha = 1 limit (T_S = T_L = T_b), which needs no reference numbers.
#include <granmix/theory/contact_values.hpp>
#include <granmix/theory/steady_state.hpp>
#include <granmix/core/version.hpp>
#include <granmix/sim/initial_states.hpp>
#include <granmix/sim/simulation.hpp>
#include <granmix/fitting/profile_fit.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace granmix::theory;
  Mixture mixture;  // seed parameters
  const auto chi = make_jenkins_mancini_chi()->evaluate(mixture, 0.5);
  const EnergyBalance elastic(mixture, 0.5, Restitution::uniform(1.0), Driving{DrivingModel::langevin, 1.0, 25.0}, chi);
  const auto s = steady_state_temperatures(elastic);
  std::printf("granmix %s (%s): %s\n", granmix::version(), granmix::git_revision(), s.BriefReport().c_str());
  const bool ok = s.converged() && std::abs(s.T_S() - 25.0) < 1e-10 && std::abs(s.T_L() - 25.0) < 1e-10;
  const EnergyBalance inelastic(mixture, 0.5, Restitution::uniform(0.94), Driving{}, chi);
  SolverOptions kinsol;
  kinsol.solver = SolverKind::kinsol;
  const auto t = steady_state_temperatures(inelastic, kinsol);
  std::printf("%s\n", t.BriefReport().c_str());
  // And a short elastic run of the installed sampler conserves energy.
  granmix::sim::ModelParameters model;
  model.alpha = {1, 1, 1};
  model.gamma = 0;
  granmix::sim::LatticeOptions lattice;
  lattice.N = 200;
  lattice.area_fraction = 0.8;
  granmix::sim::Simulation simulation(model, granmix::sim::make_s1_crystal(model, lattice, 1.0, 1), 1);
  simulation.run_until(1.0);
  const auto c = simulation.configuration();
  double kinetic = 0;
  for (size_t i = 0; i < c.size(); ++i)
    kinetic += 0.5 * model.mass(c.species[i]) * (c.vx[i] * c.vx[i] + c.vy[i] * c.vy[i]);
  std::printf("sampler: %llu collisions, T = %.12f (started at 1)\n",
              static_cast<unsigned long long>(simulation.statistics().total_collisions()), kinetic / c.size());
  const bool sampler_ok = std::abs(kinetic / c.size() - 1.0) < 1e-10 && simulation.statistics().total_collisions() > 0;
  // And the installed fitting library: a synthetic two-interface profile.
  std::vector<double> x, phi;
  for (int k = 0; k < 30; ++k) {
    x.push_back((k + 0.5) * 2.2);
    phi.push_back(0.826 + 0.0145 * (std::tanh((x.back() - 20) / 1.5) - std::tanh((x.back() - 45) / 1.5)));
  }
  const auto profile = granmix::fitting::fit_tanh_profile(x, phi, {});
  std::printf("%s\n", profile.BriefReport().c_str());
  const bool fitting_ok = std::abs(profile.phi_sol - 0.855) < 1e-6 && std::abs(profile.phi_liq - 0.826) < 1e-6;
  return ok && sampler_ok && fitting_ok && t.converged() && t.T_L() < 25.0 ? 0 : 1;
}
