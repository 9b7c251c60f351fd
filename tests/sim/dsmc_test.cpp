// Tests of sim-lite/src/dsmc.cpp (docs/dsmc.md): exact limits (elastic collisions under the
// bath: equipartition, Gaussian velocities, the Maxwellian collision frequencies of Eq. 9),
// time-step convergence, bit-identical resume, bad options; and the reference comparisons
// of issue 15: DSMC against the Sonine theory (docs/kinetic-theory.md §8) on T_i and a2_i.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "granmix/core/errors.hpp"
#include "granmix/sim/dsmc.hpp"
#include "granmix/theory/sonine.hpp"
#include "granmix/theory/transient.hpp"

using namespace granmix;
using sim::Dsmc;
using sim::DsmcDriving;
using sim::DsmcOptions;

namespace {

DsmcOptions seed_geometry(double alpha) {
  DsmcOptions o;
  o.mixture.size_ratio = 0.476;  // sigma_LS = sqrt(q), m_S = q^2, x_S = 0.5: the seed's geometry
  o.restitution = Restitution::uniform(alpha);
  o.gamma = 1.0;
  o.bath_temperature = 25.0;
  o.area_fraction = 0.1;
  o.chi = {1.0, 1.0, 1.0};
  return o;
}

theory::EnergyBalance balance_of(const DsmcOptions& o) {
  Driving d{o.driving == DsmcDriving::white_noise ? DrivingModel::white_noise : DrivingModel::langevin,
            o.driving == DsmcDriving::cooling ? 0.0 : o.gamma, o.bath_temperature, o.delta};
  return theory::EnergyBalance(o.mixture, o.area_fraction, o.restitution, d, {o.chi[0], o.chi[1], o.chi[2]});
}

bool within(const Estimate& e, double truth, double sigmas) { return std::abs(e.mean - truth) <= sigmas * e.error; }

}  // namespace

TEST_CASE("DSMC reference: elastic collisions under the bath give equipartition, Gaussian velocities and Eq. (9) rates", "[dsmc]") {
  DsmcOptions o = seed_geometry(1.0);
  o.particles = 10000;
  o.time = 40.0;
  o.equilibrate = 5.0;
  const sim::DsmcResult r = Dsmc(o).run();
  INFO("T_S " << r.T_S.mean << " +- " << r.T_S.error << ", a2_S " << r.a2_S.mean << " +- " << r.a2_S.error);
  CHECK(within(r.T_S, 25.0, 4.0));
  CHECK(within(r.T_L, 25.0, 4.0));
  CHECK(within(r.a2_S, 0.0, 4.0));
  CHECK(within(r.a2_L, 0.0, 4.0));
  CHECK(r.T_S.error < 0.005 * 25.0);
  // Elastic: the velocities stay Maxwellian at T_b, so Eq. (9) is exact for the frequencies,
  // and no energy is lost on average by the pair (n_i loss_ij omega_ij + n_j loss_ji omega_ji = 0).
  const theory::EnergyBalance b = balance_of(o);
  const double x[2] = {static_cast<double>(r.N_S), static_cast<double>(r.N_L)};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const Estimate& f = r.collision_frequency[2 * i + j];
      const double expected = b.collision_frequency(i, j, {25.0, 25.0});
      INFO("pair " << i << j << ": " << f.mean << " +- " << f.error << " vs Eq. (9) " << expected);
      CHECK(within(f, expected, 4.0));
      CHECK(f.error < 0.01 * expected);
    }
  const double exchange = x[0] * r.collision_frequency[1].mean * r.energy_loss_per_collision[1].mean +
                          x[1] * r.collision_frequency[2].mean * r.energy_loss_per_collision[2].mean;
  const double scale = x[0] * r.collision_frequency[1].mean * 25.0;
  CHECK(std::abs(exchange) < 0.02 * scale);
}

TEST_CASE("DSMC: the same seed gives the same run, and a resumed run is bit-identical", "[dsmc]") {
  DsmcOptions o = seed_geometry(0.8);
  o.particles = 2000;
  o.time = 6.0;
  o.equilibrate = 1.0;
  o.blocks = 4;
  const sim::DsmcResult a = Dsmc(o).run();
  const sim::DsmcResult b = Dsmc(o).run();
  CHECK(a.T_S.mean == b.T_S.mean);
  CHECK(a.collisions == b.collisions);
  const std::string path = (std::filesystem::temp_directory_path() / "granmix_dsmc_resume_test.bin").string();
  {
    Dsmc interrupted(o);
    interrupted.set_checkpoint(path, interrupted.total_steps() / 3);
    interrupted.stop_after_checkpoints(1);
    CHECK_THROWS_AS(interrupted.run(), sim::DsmcInterrupted);
  }
  Dsmc resumed = Dsmc::resume(path);
  const sim::DsmcResult c = resumed.run();
  CHECK(c.T_S.mean == a.T_S.mean);
  CHECK(c.T_L.error == a.T_L.error);
  CHECK(c.a2_L.mean == a.a2_L.mean);
  CHECK(c.collisions == a.collisions);
  // A corrupted checkpoint is refused.
  {
    std::FILE* f = std::fopen(path.c_str(), "r+b");
    REQUIRE(f);
    std::fseek(f, 200, SEEK_SET);
    std::fputc(0x55, f);
    std::fclose(f);
  }
  CHECK_THROWS_AS(Dsmc::resume(path), granmix::InputError);  // a bad file (exit 2), not a failed run
  std::filesystem::remove(path);
  o.seed = 2;
  CHECK(Dsmc(o).run().T_S.mean != a.T_S.mean);
}

TEST_CASE("DSMC: bad options name the option, the value and the range", "[dsmc]") {
  DsmcOptions o = seed_geometry(0.9);
  std::string why;
  o.particles = 1;
  CHECK_FALSE(o.IsValid(&why));
  CHECK(why.find("N") != std::string::npos);
  o = seed_geometry(0.9);
  o.gamma = 0.0;
  CHECK_THROWS_WITH(Dsmc(o), Catch::Contains("gamma") && Catch::Contains("cooling"));
  o = seed_geometry(0.9);
  o.chi = {0.0, 0.0, 0.0};
  CHECK_THROWS_AS(Dsmc(o), ParameterError);
  o = seed_geometry(0.9);
  o.time_step_factor = std::nan("");
  CHECK_THROWS_WITH(Dsmc(o), Catch::Contains("dt-factor"));
}

TEST_CASE("DSMC reference: time-step convergence (Strang splitting)", "[dsmc][physics]") {
  DsmcOptions o = seed_geometry(0.7);
  o.particles = 10000;
  o.time = 60.0;
  o.time_step_factor = 0.2;
  const sim::DsmcResult coarse = Dsmc(o).run();
  o.time_step_factor = 0.05;
  o.sample_every = 20;
  const sim::DsmcResult fine = Dsmc(o).run();
  const double e = std::hypot(coarse.T_S.error, fine.T_S.error), ea = std::hypot(coarse.a2_S.error, fine.a2_S.error);
  INFO("T_S " << coarse.T_S.mean << " vs " << fine.T_S.mean << " +- " << e);
  CHECK(std::abs(coarse.T_S.mean - fine.T_S.mean) <= 4.0 * e);
  CHECK(std::abs(coarse.a2_S.mean - fine.a2_S.mean) <= 4.0 * ea);
}

namespace {
struct Mixture5 {
  const char* name;
  double q, xs;
  std::optional<double> mass_ratio;
  bool additive;
  double alpha;
};
}  // namespace

TEST_CASE("DSMC reference: Sonine theory within 0.3 % on T_i and 0.005 on a2_i", "[dsmc][physics]") {
  // The seed's geometry at alpha = 0.94 and 0.85, and four other mixtures (mass ratios 4 and 10,
  // an additive one, alpha = 0.5); chi = 1 (Boltzmann), gamma = 1, T_b = 25.
  const Mixture5 cases[] = {
      {"seed, alpha 0.94", 0.476, 0.5, std::nullopt, false, 0.94},
      {"seed, alpha 0.85", 0.476, 0.5, std::nullopt, false, 0.85},
      {"mass ratio 4", 0.5, 0.5, 0.25, false, 0.8},
      {"mass ratio 10", 0.476, 0.3, 0.1, false, 0.9},
      {"additive", 0.6, 0.6, std::nullopt, true, 0.7},
      {"seed, alpha 0.5", 0.476, 0.5, std::nullopt, false, 0.5},
  };
  for (const Mixture5& c : cases) {
    DsmcOptions o = seed_geometry(c.alpha);
    o.mixture.size_ratio = c.q;
    o.mixture.small_fraction = c.xs;
    o.mixture.mass_ratio = c.mass_ratio;
    if (c.additive) o.mixture.contact_rule = ContactRule::additive;
    o.particles = 20000;
    o.time = 100.0;
    const sim::DsmcResult r = Dsmc(o).run();
    const theory::SonineSummary s = theory::sonine_steady_state(balance_of(o));
    REQUIRE(s.converged());
    const Estimate* T[2] = {&r.T_S, &r.T_L};
    const Estimate* a2[2] = {&r.a2_S, &r.a2_L};
    std::printf("%-18s DSMC T %.4f(%.4f) %.4f(%.4f) a2 %.5f(%.5f) %.5f(%.5f) | Sonine T %.4f %.4f a2 %.5f %.5f | Maxwell T %.4f %.4f\n",
                c.name, r.T_S.mean, r.T_S.error, r.T_L.mean, r.T_L.error, r.a2_S.mean, r.a2_S.error, r.a2_L.mean,
                r.a2_L.error, s.T_S(), s.T_L(), s.cumulants[0], s.cumulants[1], s.maxwellian[0], s.maxwellian[1]);
    for (int i = 0; i < 2; ++i) {
      INFO(c.name << " species " << i << ": DSMC T " << T[i]->mean << " +- " << T[i]->error << ", Sonine " << s.temperatures[i]
                  << "; a2 " << a2[i]->mean << " +- " << a2[i]->error << " vs " << s.cumulants[i]);
      CHECK(T[i]->error < 1e-3 * s.temperatures[i]);  // the reference is sharper than the tolerance
      CHECK(std::abs(T[i]->mean / s.temperatures[i] - 1.0) <= 0.003);
      CHECK(a2[i]->error < 0.0015);
      CHECK(std::abs(a2[i]->mean - s.cumulants[i]) <= 0.005);
    }
  }
}

TEST_CASE("DSMC reference: cooling-state temperature ratio, Sonine within 1 % for alpha >= 0.6", "[dsmc][physics]") {
  for (double alpha : {0.9, 0.75, 0.6}) {
    DsmcOptions o = seed_geometry(alpha);
    o.driving = DsmcDriving::cooling;
    o.particles = 20000;
    o.equilibrate = 30.0;  // mean free times
    o.time = 300.0;
    const sim::DsmcResult r = Dsmc(o).run();
    const theory::SonineCoolingState s = theory::sonine_homogeneous_cooling_state(balance_of(o));
    const theory::CoolingState m = theory::homogeneous_cooling_state(balance_of(o));
    std::printf("HCS alpha %.2f: DSMC T_S/T_L %.5f(%.5f) a2 %.5f(%.5f) %.5f(%.5f) | Sonine %.5f a2 %.5f %.5f | Maxwell %.5f\n",
                alpha, r.T_ratio.mean, r.T_ratio.error, r.a2_S.mean, r.a2_S.error, r.a2_L.mean, r.a2_L.error,
                s.temperature_ratio, s.cumulants[0], s.cumulants[1], m.temperature_ratio);
    INFO("alpha " << alpha << ": DSMC " << r.T_ratio.mean << " +- " << r.T_ratio.error << ", Sonine " << s.temperature_ratio);
    CHECK(r.T_ratio.error < 0.003 * r.T_ratio.mean);
    CHECK(std::abs(s.temperature_ratio / r.T_ratio.mean - 1.0) <= 0.01);
  }
}

TEST_CASE("DSMC reference: Delta model without a bath, Sonine within 1 %", "[dsmc][physics][delta]") {
  // docs/kinetic-theory.md Eq. (40) (Maxwellian) and Eq. (42) (Sonine) against the Boltzmann
  // solution of the Delta model (alpha = 0.9, Delta = 1, gamma = 0, chi = 1, phi = 0.02).
  DsmcOptions o = seed_geometry(0.9);
  o.gamma = 0.0;
  o.delta = 1.0;
  o.bath_temperature = 37.0;  // the initial temperature
  o.area_fraction = 0.02;
  o.particles = 20000;
  o.equilibrate = 100.0;
  o.time = 200.0;
  const sim::DsmcResult r = Dsmc(o).run();
  const theory::SonineSummary s = theory::sonine_steady_state(balance_of(o));
  REQUIRE(s.converged());
  std::printf("Delta model: DSMC T %.4f(%.4f) %.4f(%.4f) a2 %.4f %.4f | Sonine %.4f %.4f a2 %.4f %.4f | Maxwell %.4f %.4f\n",
              r.T_S.mean, r.T_S.error, r.T_L.mean, r.T_L.error, r.a2_S.mean, r.a2_L.mean, s.T_S(), s.T_L(),
              s.cumulants[0], s.cumulants[1], s.maxwellian[0], s.maxwellian[1]);
  CHECK(std::abs(r.T_S.mean / s.T_S() - 1.0) <= 0.01);
  CHECK(std::abs(r.T_L.mean / s.T_L() - 1.0) <= 0.01);
  CHECK(r.a2_S.mean < 0.0);
  CHECK(s.cumulants[0] < 0.0);
  // At alpha = 1 without a bath nothing removes the injected energy: refused.
  o.restitution = Restitution::uniform(1.0);
  CHECK_THROWS_WITH(Dsmc(o), Catch::Contains("grow without bound"));
}

TEST_CASE("DSMC reference: one component under white noise, and the Maxwellian limit alpha -> 1", "[dsmc][physics]") {
  // One component (q = 1, equal masses): a2 is van Noije & Ernst's driven first-Sonine value to
  // within the known accuracy of the first Sonine approximation (0.005), T_S = T_L.
  DsmcOptions o = seed_geometry(0.5);  // a2 = 0.036 (at alpha ~ 0.7 it changes sign)
  o.mixture.size_ratio = 1.0;
  o.mixture.mass_ratio = 1.0;
  o.driving = DsmcDriving::white_noise;
  o.gamma = 0.5;
  o.bath_temperature = 3.0;
  o.particles = 20000;
  o.time = 80.0;
  const sim::DsmcResult r = Dsmc(o).run();
  const double a = 0.5;
  const double vne = 16 * (1 - a) * (1 - 2 * a * a) / (185 - 153 * a + 30 * a * a * (1 - a));
  const theory::SonineSummary s = theory::sonine_steady_state(balance_of(o));
  INFO("a2 DSMC " << r.a2_S.mean << " +- " << r.a2_S.error << ", van Noije-Ernst " << vne << "; T DSMC " << r.T.mean
                  << " +- " << r.T.error << ", Sonine " << s.T_S());
  CHECK(std::abs(r.a2_S.mean - vne) < 0.005);
  CHECK(std::abs(r.a2_L.mean - vne) < 0.005);
  CHECK(within(r.T_ratio, 1.0, 4.0));
  CHECK(std::abs(r.T.mean / s.T_S() - 1.0) < 0.003);
  // Nearly elastic: the Maxwellian theory is exact to first order in 1 - alpha, so DSMC and
  // Maxwellian agree to well below the 0.3 % Sonine-level effects of alpha = 0.85.
  DsmcOptions e = seed_geometry(0.99);
  e.particles = 20000;
  e.time = 60.0;
  const sim::DsmcResult re = Dsmc(e).run();
  const theory::SteadyStateSummary m = theory::steady_state_temperatures(balance_of(e));
  INFO("alpha 0.99: DSMC " << re.T_S.mean << " +- " << re.T_S.error << ", Maxwellian " << m.T_S());
  CHECK(std::abs(re.T_S.mean - m.T_S()) <= 4.0 * re.T_S.error + 2e-4 * m.T_S());
  CHECK(std::abs(re.T_L.mean - m.T_L()) <= 4.0 * re.T_L.error + 2e-4 * m.T_L());
  CHECK(std::abs(re.a2_S.mean) < 0.003);
}
