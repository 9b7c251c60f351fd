// Time of a chi branch fit and of an alpha fit on 100 points (synthetic data
// from the models themselves), one core. Prints a Markdown table.
#include <chrono>
#include <cstdio>
#include <random>

#include "granmix/fitting/chi_fit.hpp"
#include "granmix/fitting/temperature.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/steady_state.hpp"

using namespace granmix;
using clock_type = std::chrono::steady_clock;

int main() {
  theory::Mixture m;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto jm = theory::make_jenkins_mancini_chi();
  std::vector<fitting::ChiPoint> chi_data;
  std::vector<fitting::MeasuredPoint> t_data;
  const theory::Driving d{theory::DrivingModel::langevin, 1.0, 34.175};
  for (int k = 0; k < 100; ++k) {
    const double phi = 0.02 + 0.78 * k / 99.0;
    const auto chi = jm->evaluate(m, phi);
    fitting::ChiPoint p{phi, {chi.SS, chi.LS, chi.LL}, {0.02 * chi.SS, 0.02 * chi.LS, 0.02 * chi.LL}};
    for (int j = 0; j < 3; ++j) p.chi[j] += p.error[j] * g(rng);
    chi_data.push_back(p);
    const auto s = theory::steady_state_temperatures(theory::EnergyBalance(m, phi, theory::Restitution::uniform(0.9), d, chi));
    t_data.push_back({"fluid", phi, chi, s.T_S() * (1 + 0.005 * g(rng)), 0.005 * s.T_S(), s.T_L() * (1 + 0.005 * g(rng)),
                      0.005 * s.T_L(), s.mean_temperature, 0.005 * s.mean_temperature});
  }
  auto time = [](auto&& f, int repeat) {
    const auto t0 = clock_type::now();
    for (int r = 0; r < repeat; ++r) f();
    return std::chrono::duration<double>(clock_type::now() - t0).count() / repeat;
  };
  const double chi_fit = time([&] { fitting::fit_chi_branch(chi_data, m, {fitting::Branch::fluid, 0.84}); }, 20);
  fitting::TemperatureFitSummary last;
  const double alpha_fit = time([&] {
    last = fitting::fit_temperatures(t_data, m, theory::Restitution::uniform(0.97), d, {fitting::FreeParameter::alpha});
  }, 5);
  std::printf("| fit (100 points) | wall time |\n|---|---|\n");
  std::printf("| chi branch fit (fluid, 3 pairs x 2 parameters, with covariances) | %.3g ms |\n", chi_fit * 1e3);
  std::printf("| alpha fit (200 residuals, central differences through the steady-state solver) | %.3g ms |\n", alpha_fit * 1e3);
  std::printf("\nalpha fit result: %s\n", last.BriefReport().c_str());
  return 0;
}
