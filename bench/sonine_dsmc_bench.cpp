// Cost of the first Sonine correction relative to the Maxwellian solve (issue 15 goal: < 3x),
// and DSMC collisions per second. Ratios are measured in one run (absolute times on shared
// machines are noise). See bench/README.md.
#include <algorithm>
#include <chrono>
#include <memory>
#include <cstdio>
#include <random>
#include <vector>

#include "granmix/sim/dsmc.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/sonine.hpp"
#include "granmix/theory/steady_state.hpp"

using namespace granmix;
using namespace granmix::theory;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <class F>
double time_per_call(const std::vector<EnergyBalance>& points, int repeats, F solve) {
  double sink = 0.0;
  const auto t0 = Clock::now();
  for (int r = 0; r < repeats; ++r)
    for (const auto& b : points) sink += solve(b);
  const double t = seconds_since(t0) / (static_cast<double>(repeats) * static_cast<double>(points.size()));
  if (sink == 12345.678) std::printf("?");
  return t;
}

}  // namespace

int main() {
  // (a) A T(phi) curve: one mixture, 1000 area fractions (the collision-moment polynomials
  // depend on the masses and alpha only, so they are built once: the warm cost).
  std::vector<EnergyBalance> curve;
  const auto lens = make_lens_fluid_chi();
  Mixture seed;
  for (int k = 0; k < 1000; ++k) {
    const double phi = 0.01 + 0.8 * k / 999.0;
    curve.emplace_back(seed, phi, Restitution::uniform(0.85), Driving{DrivingModel::langevin, 1.0, 25.0},
                       lens->evaluate(seed, phi));
  }
  (void)sonine_steady_state(curve.front());  // build the polynomials once
  // Nine rounds, the two solves alternating; the best round of each (the machine's noise only ever
  // adds time) and the range of the per-round ratios.
  double t_max = 1e300, t_son = 1e300, ratio_lo = 1e300, ratio_hi = 0.0;
  for (int round = 0; round < 9; ++round) {
    const double m = time_per_call(curve, 2, [](const EnergyBalance& b) { return steady_state_temperatures(b).temperatures[0]; });
    const double s = time_per_call(curve, 2, [](const EnergyBalance& b) { return sonine_steady_state(b).temperatures[0]; });
    t_max = std::min(t_max, m), t_son = std::min(t_son, s);
    ratio_lo = std::min(ratio_lo, s / m), ratio_hi = std::max(ratio_hi, s / m);
  }
  // (b) A new mixture at every solve (random q, alpha): the polynomials are built each time.
  std::vector<EnergyBalance> random_points;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    Mixture m;
    m.size_ratio = 0.3 + 0.7 * u(rng);
    const double phi = 0.01 + 0.5 * u(rng);
    random_points.emplace_back(m, phi, Restitution::uniform(0.6 + 0.4 * u(rng)),
                               Driving{DrivingModel::langevin, 1.0, 25.0}, lens->evaluate(m, phi));
  }
  const double t_max_cold = time_per_call(random_points, 1, [](const EnergyBalance& b) { return steady_state_temperatures(b).temperatures[0]; });
  const double t_son_cold = time_per_call(random_points, 1, [](const EnergyBalance& b) { return sonine_steady_state(b).temperatures[0]; });
  // Where a Sonine solve's time goes: building the balance, one residual (a_i eliminated), iterations.
  const double t_build = time_per_call(curve, 5, [](const EnergyBalance& b) { return SonineBalance(b).maxwellian().area_fraction(); });
  double t_residual = 0.0, t_max_residual = 0.0;
  {
    const SonineBalance one(curve[300]);
    double sink = 0.0;
    auto t0 = Clock::now();
    for (int k = 0; k < 1000000; ++k) sink += one.eliminated_time_derivative({10.0 + 1e-6 * k, 11.0})[0];
    t_residual = seconds_since(t0) / 1e6;
    t0 = Clock::now();
    for (int k = 0; k < 1000000; ++k) {
      Temperatures F{};
      curve[300].evaluate({10.0 + 1e-6 * k, 11.0}, F, nullptr);
      sink += F[0];
    }
    t_max_residual = seconds_since(t0) / 1e6;
    if (sink == 12345.678) std::printf("?");
  }
  double iterations = 0;
  for (const auto& b : curve) iterations += sonine_steady_state(b).iterations;
  std::printf("Sonine solve parts: balance %.3g s, one residual %.3g s (Maxwellian residual %.3g s), %.2f Broyden iterations per solve\n",
              t_build, t_residual, t_max_residual, iterations / static_cast<double>(curve.size()));
  std::printf("Sonine vs Maxwellian steady state, per solve:\n");
  std::printf("  T(phi) curve (polynomials cached):  Maxwellian %.3g s, Sonine %.3g s, ratio %.2f (best rounds; per round %.2f-%.2f)\n",
              t_max, t_son, t_son / t_max, ratio_lo, ratio_hi);
  std::printf("  new mixture every solve (cold):     Maxwellian %.3g s, Sonine %.3g s, ratio %.1f\n", t_max_cold, t_son_cold,
              t_son_cold / t_max_cold);

  // DSMC collisions per second, seed geometry, N = 20000.
  for (auto driving : {sim::DsmcDriving::langevin, sim::DsmcDriving::cooling}) {
    sim::DsmcOptions o;
    o.restitution = Restitution::uniform(0.85);
    o.driving = driving;
    o.area_fraction = 0.1;
    o.chi = {1.0, 1.0, 1.0};
    o.particles = 20000;
    o.equilibrate = 2.0;
    o.time = driving == sim::DsmcDriving::cooling ? 200.0 : 40.0;
    const sim::DsmcResult r = sim::Dsmc(o).run();
    std::printf("DSMC %-9s N = 20000, dt-factor 0.1: %.3g collisions/s (%llu collisions, %.2f per particle per step)\n",
                sim::to_string(driving).c_str(), r.collisions_per_second, static_cast<unsigned long long>(r.collisions),
                2.0 * static_cast<double>(r.collisions) / (20000.0 * static_cast<double>(r.steps)));
  }
  return 0;
}
