// Tests of sim-lite/src/sampler.cpp: the sampler's physics against independent
// truths (equipartition at alpha = 1, a published hard-disk equation of state,
// the contact theorem, the kinetic theory in the dilute limit) and exact restarts.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>

#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"
#include "granmix/sim/dsmc.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/sampler.hpp"
#include "granmix/theory/sonine.hpp"
#include "granmix/theory/steady_state.hpp"

using namespace granmix;
using namespace granmix::sim;

namespace {
SampleResult sample_fluid(const ModelParameters& m, std::size_t N, double phi, double xs, const SampleOptions& o,
                          std::uint64_t seed) {
  FluidOptions f;
  f.N = N;
  f.area_fraction = phi;
  f.small_fraction = xs;
  Simulation sim(m, make_fluid(m, f, m.bath_temperature, seed), seed);
  Sampler sampler(std::move(sim), o);
  return sampler.run();
}
SampleOptions sample_options(double equilibrate, double time, int blocks, double sample_interval) {
  SampleOptions o;
  o.equilibrate = equilibrate, o.time = time, o.blocks = blocks, o.sample_interval = sample_interval;
  return o;
}
ModelParameters seed_model(double alpha = 0.94, double Tb = 34.175) {
  ModelParameters m;
  m.alpha = {alpha, alpha, alpha};
  m.bath_temperature = Tb;
  return m;
}
// The 10 T_b start of the equilibration tests: N = 400, phi = 0.3, alpha = 0.9, T_b = 25,
// dt = 0.005, velocities drawn at ten times the bath temperature.
ModelParameters hot_start_model() {
  ModelParameters m;
  m.alpha = {0.9, 0.9, 0.9};
  m.bath_temperature = 25;
  m.bath_interval = 0.005;
  return m;
}
Simulation hot_start(const ModelParameters& m, std::uint64_t seed) {
  FluidOptions f;
  f.N = 400;
  f.area_fraction = 0.3;
  return Simulation(m, make_fluid(m, f, 10 * m.bath_temperature, seed), seed);  // T = 10 T_b
}
bool within(const Estimate& e, double truth, double sigmas, double relative = 0.0) {
  return std::abs(e.mean - truth) <= sigmas * e.error + relative * std::abs(truth);
}
}  // namespace

TEST_CASE("alpha = 1 with the bath: T_S = T_L = T_b at low and high density", "[sim][sampler][physics]") {
  // Equipartition at the bath temperature is exact for elastic disks; the exact
  // Ornstein-Uhlenbeck kick keeps it exact for any dt (docs/sampler.md §3).
  ModelParameters m;
  m.alpha = {1, 1, 1};
  m.bath_temperature = 25;
  m.bath_interval = 0.05;  // deliberately coarse: exactness must not depend on dt
  SampleOptions o;
  o.equilibrate = 1;
  // 20 blocks of 2 time units (4 relaxation times 1/(2 gamma) each): with fewer, the
  // block error itself scatters so much that a 4-sigma check fails for some seeds.
  o.time = 40;
  o.sample_interval = 0.2;
  o.blocks = 20;
  // Both kick schedules (docs/sampler.md §3): each particle still gets one exact OU step per dt.
  m.kick_schedule = GENERATE(KickSchedule::staggered, KickSchedule::synchronous);
  for (double phi : {0.1, 0.75}) {
    const SampleResult r = sample_fluid(m, 600, phi, 0.5, o, 21);
    INFO("kick schedule " << to_string(m.kick_schedule) << " phi " << phi << " T_S " << r.T_S.mean << " +- " << r.T_S.error << " T_L " << r.T_L.mean << " +- " << r.T_L.error);
    CHECK(within(r.T_S, 25.0, 4.0));
    CHECK(within(r.T_L, 25.0, 4.0));
    CHECK(r.T_S.error < 0.02 * 25.0);  // precise enough to see a per-cent bias
    CHECK(std::abs(r.kurtosis[1].mean) < 0.1);  // Maxwellian
    // Second method for the pressure: the Enskog Z of docs/kinetic-theory.md Eq. (39), fed the
    // measured collision-route chi and T, is exact for elastic disks in equilibrium (velocities
    // uncorrelated with positions); the sampler measures Z from the collisional virial (Eq. S3).
    const theory::EnergyBalance b(theory::Mixture{}, r.phi, theory::Restitution::uniform(1.0), theory::Driving{},
                                  {r.chi[0].mean, r.chi[1].mean, r.chi[2].mean});
    const double Z = b.compressibility_factor({r.T_S.mean, r.T_L.mean});
    INFO("Z sampler " << r.Z.mean << " +- " << r.Z.error << ", Enskog with the measured chi " << Z);
    CHECK(within(r.Z, Z, 4.0, 0.003));
    // Elastic: a like pair loses nothing (the two partners' changes cancel in each collision),
    // and what S gains from L in S-L collisions L loses: N_S omega_SL loss_SL + N_L omega_LS loss_LS = 0.
    CHECK(std::abs(r.energy_loss_per_collision[0].mean) < 1e-9 * 25.0);
    CHECK(std::abs(r.energy_loss_per_collision[3].mean) < 1e-9 * 25.0);
    const double exchange = r.N_S * r.collision_frequency[1].mean * r.energy_loss_per_collision[1].mean +
                            r.N_L * r.collision_frequency[2].mean * r.energy_loss_per_collision[2].mean;
    CHECK(std::abs(exchange) < 1e-9 * r.N_S * r.collision_frequency[1].mean * 25.0);
    CHECK(r.N_S * r.collision_frequency[1].mean == Approx(r.N_L * r.collision_frequency[2].mean).epsilon(1e-12));
  }
}

TEST_CASE("elastic hard disks: Z(phi) against Henderson's equation of state", "[sim][sampler][physics]") {
  // Henderson, Mol. Phys. 30, 971 (1975): Z = (1 + phi^2/8)/(1 - phi)^2. Against
  // MD data it is accurate to about 1% in the stable fluid up to phi ~ 0.6 (Liu's
  // MD-fitted EOS, arXiv:2010.10624, differs from it by 0.5% at 0.5 and 1.2% at 0.6).
  // Tolerance: 2% + 3 sigma; finite-size effects at N = 900 are far smaller.
  ModelParameters m;
  m.size_ratio = 1.0;
  m.alpha = {1, 1, 1};
  m.gamma = 0;  // NVE
  m.bath_temperature = 1.0;
  SampleOptions o;
  o.equilibrate = 2;
  o.time = 10;
  o.sample_interval = 0.1;
  for (double phi : {0.2, 0.4, 0.6}) {
    const SampleResult r = sample_fluid(m, 900, phi, 0.0, o, 5);
    const double henderson = (1 + phi * phi / 8) / ((1 - phi) * (1 - phi));
    INFO("phi " << phi << " Z " << r.Z.mean << " +- " << r.Z.error << " Henderson " << henderson);
    CHECK(within(r.Z, henderson, 3.0, 0.02));
    // Contact theorem (one component): Z = 1 + 2 phi chi, with chi from g(r) at contact.
    const Estimate from_contact{1 + 2 * phi * r.chi_contact[2].mean, 2 * phi * r.chi_contact[2].error};
    INFO("contact route " << from_contact.mean << " +- " << from_contact.error);
    // The contact route extrapolates a noisy histogram: its error estimate (jackknife
    // over 10 blocks) is itself uncertain, hence 4 sigma + 2%.
    CHECK(std::abs(from_contact.mean - r.Z.mean) < 4 * std::hypot(from_contact.error, r.Z.error) + 0.02 * r.Z.mean);
  }
}

TEST_CASE("binary elastic mixture: virial pressure equals the contact-value route", "[sim][sampler][physics]") {
  // Z = 1 + (pi/2) n sum_ij x_i x_j sigma_ij^2 chi_ij (contact theorem, 2D), with
  // chi_ij from g_ij(r) extrapolated to contact: a second, independent route.
  ModelParameters m;  // non-additive sigma_LS = sqrt(q)
  m.alpha = {1, 1, 1};
  m.gamma = 0;
  m.bath_temperature = 1.0;
  SampleOptions o;
  o.equilibrate = 2;
  o.time = 10;
  o.sample_interval = 0.1;
  const double phi = 0.6;
  const SampleResult r = sample_fluid(m, 1000, phi, 0.5, o, 8);
  const double n = r.N / (r.Lx * r.Ly);
  const double x[2] = {static_cast<double>(r.N_S) / r.N, static_cast<double>(r.N_L) / r.N};
  double sum = 0, var = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      const double weight = std::numbers::pi / 2 * n * x[a] * x[b] * std::pow(m.contact_distance(a, b), 2);
      sum += weight * r.chi_contact[pair_index(a, b)].mean;
      var += std::pow(weight * r.chi_contact[pair_index(a, b)].error, 2);  // (errors of SL, LS are one: conservative)
    }
  const double Z_contact = 1 + sum;
  INFO("Z virial " << r.Z.mean << " +- " << r.Z.error << " contact route " << Z_contact << " +- " << std::sqrt(var));
  CHECK(std::abs(Z_contact - r.Z.mean) < 4 * std::sqrt(var + r.Z.error * r.Z.error) + 0.02 * r.Z.mean);
  CHECK(std::sqrt(var) < 0.05 * r.Z.mean);  // precise enough to mean something
  // In equilibrium the collision-frequency route gives the same contact values.
  for (int p = 0; p < 3; ++p) {
    INFO("pair " << p << " contact " << r.chi_contact[p].mean << " +- " << r.chi_contact[p].error << " collision "
                 << r.chi[p].mean << " +- " << r.chi[p].error);
    CHECK(std::abs(r.chi_difference[p].mean) < 4 * r.chi_difference[p].error + 0.02 * r.chi[p].mean);
  }
}

TEST_CASE("dilute inelastic mixture: T_S and T_L agree with the kinetic theory", "[sim][sampler][physics][theory]") {
  // The judge of docs/kinetic-theory.md: at phi = 0.02 (chi ~ 1) the derived
  // balance (Eq. 14) must reproduce the measured temperatures within a few per
  // cent; the seed's printed equation (cross term twice too large) would not.
  ModelParameters m;
  m.alpha = {0.8, 0.8, 0.8};
  m.gamma = 0.05;  // weak bath: collisions matter even in the dilute gas
  m.bath_temperature = 25;
  m.bath_interval = 0.05;  // gamma dt = 0.0025
  SampleOptions o;
  o.equilibrate = 40;
  o.time = 100;
  o.sample_interval = 0.5;
  const double phi = 0.02;
  const SampleResult r = sample_fluid(m, 1000, phi, 0.5, o, 13);
  theory::Mixture mix;
  const theory::Driving d{theory::DrivingModel::langevin, 0.05, 25.0};
  const theory::ContactValues chi{r.chi[0].mean, r.chi[1].mean, r.chi[2].mean};
  const auto with_measured_chi = theory::steady_state_temperatures(
      theory::EnergyBalance(mix, phi, theory::Restitution::uniform(0.8), d, chi));
  const auto with_chi_one = theory::steady_state_temperatures(
      theory::EnergyBalance(mix, phi, theory::Restitution::uniform(0.8), d, {1, 1, 1}));
  INFO("sim T_S " << r.T_S.mean << " +- " << r.T_S.error << ", T_L " << r.T_L.mean << " +- " << r.T_L.error
                  << "; theory " << with_measured_chi.T_S() << ", " << with_measured_chi.T_L() << "; chi = 1: "
                  << with_chi_one.T_S() << ", " << with_chi_one.T_L());
  REQUIRE(with_measured_chi.converged());
  CHECK(within(r.T_S, with_measured_chi.T_S(), 3.0, 0.02));
  CHECK(within(r.T_L, with_measured_chi.T_L(), 3.0, 0.02));
  CHECK(within(r.T_S, with_chi_one.T_S(), 3.0, 0.04));
  CHECK(within(r.T_L, with_chi_one.T_L(), 3.0, 0.04));
  // The seed's printed equation has the cross term twice too large, i.e. chi_LS
  // doubled in Eq. (14): it predicts ~15% colder species and must be rejected.
  const auto misprint = theory::steady_state_temperatures(theory::EnergyBalance(
      mix, phi, theory::Restitution::uniform(0.8), d, {chi.SS, 2 * chi.LS, chi.LL}));
  CHECK(std::abs(r.T_S.mean - misprint.T_S()) > 10 * r.T_S.error);
  CHECK(std::abs(r.T_L.mean - misprint.T_L()) > 10 * r.T_L.error);
  // Non-equipartition is resolved: the lighter species is measurably colder.
  CHECK(r.T_L.mean - r.T_S.mean > 5 * std::hypot(r.T_S.error, r.T_L.error));
  // The error budget's per-collision numbers (docs/kinetic-theory.md Eq. 38) at the measured T
  // and chi: frequencies (exact by construction of the collision-route chi) and the energy
  // lost per collision, which the Maxwellian theory gets within a few per cent when dilute.
  const theory::EnergyBalance at(mix, phi, theory::Restitution::uniform(0.8), d, chi);
  const theory::Temperatures T{r.T_S.mean, r.T_L.mean};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const Estimate& loss = r.energy_loss_per_collision[2 * i + j];
      INFO("pair " << i << j << ": loss per collision " << loss.mean << " +- " << loss.error << ", theory "
                   << at.energy_loss_per_collision(i, j, T));
      CHECK(r.collision_frequency[2 * i + j].mean == Approx(at.collision_frequency(i, j, T)).epsilon(0.02));
      if (i == j) CHECK(within(loss, at.energy_loss_per_collision(i, j, T), 3.0, 0.05));
    }
  // Per S-L collision the pair loses (1 - alpha^2) m_SL <(g.n)^2>_coll / 2 > 0 in total.
  const double pair_loss = r.energy_loss_per_collision[1].mean + r.energy_loss_per_collision[2].mean;
  const double theory_pair = at.energy_loss_per_collision(0, 1, T) + at.energy_loss_per_collision(1, 0, T);
  CHECK(pair_loss == Approx(theory_pair).epsilon(0.05));
}

TEST_CASE("DSMC reference: the dilute sampler agrees with DSMC fed its own chi", "[sim][sampler][physics][dsmc]") {
  // At phi = 0.01 molecular chaos holds: the EDMD sampler and the DSMC solution of the
  // Enskog equation with the sampler's collision-route chi must give the same T_i (issue 15:
  // within the errors plus 0.3 %). A weak bath (gamma = 0.05) lets the collisions set T_i.
  ModelParameters m;
  m.alpha = {0.7, 0.7, 0.7};
  m.gamma = 0.05;
  m.bath_temperature = 25;
  m.bath_interval = 0.05;
  SampleOptions o;
  o.equilibrate = 60;
  o.time = 300;
  o.sample_interval = 0.5;
  o.blocks = 15;
  const double phi = 0.01;
  const SampleResult r = sample_fluid(m, 3000, phi, 0.5, o, 29);
  DsmcOptions d;
  d.restitution = granmix::Restitution::uniform(0.7);
  d.gamma = 0.05;
  d.bath_temperature = 25;
  d.area_fraction = phi;
  d.chi = {r.chi[0].mean, r.chi[1].mean, r.chi[2].mean};
  d.particles = 20000;
  d.equilibrate = 60;
  d.time = 300;
  d.blocks = 15;
  const DsmcResult s = Dsmc(d).run();
  INFO("EDMD T_S " << r.T_S.mean << " +- " << r.T_S.error << ", T_L " << r.T_L.mean << " +- " << r.T_L.error
                   << "; DSMC " << s.T_S.mean << " +- " << s.T_S.error << ", " << s.T_L.mean << " +- " << s.T_L.error
                   << "; chi " << d.chi[0] << " " << d.chi[1] << " " << d.chi[2]);
  const Estimate dS{r.T_S.mean - s.T_S.mean, std::hypot(r.T_S.error, s.T_S.error)};
  const Estimate dL{r.T_L.mean - s.T_L.mean, std::hypot(r.T_L.error, s.T_L.error)};
  CHECK(std::abs(dS.mean) <= 3.0 * dS.error + 0.003 * s.T_S.mean);
  CHECK(std::abs(dL.mean) <= 3.0 * dL.error + 0.003 * s.T_L.mean);
  CHECK(r.T_S.error < 0.01 * r.T_S.mean);  // the comparison resolves per-cent effects
  // Inelastic and dilute: the species are far below the bath and apart from each other.
  CHECK(s.T_L.mean - s.T_S.mean > 10.0 * s.T_S.error);
}

TEST_CASE("Delta model, dilute: the sampler agrees with the Sonine theory within 1 %", "[sim][sampler][physics][delta]") {
  // Issue 15: sampler and theory within 1 % in the dilute limit. No bath: the Delta model alone
  // drives (alpha = 0.9, Delta = 1; T ~ 37, far above what a bath would set). The Maxwellian theory
  // is listed: it runs 1-2 % cold for the light species here (a2_S ~ -0.05).
  ModelParameters m;
  m.alpha = {0.9, 0.9, 0.9};
  m.gamma = 0;
  m.delta = 1.0;
  m.bath_temperature = 37;  // the initial temperature
  SampleOptions o;
  o.equilibrate = 50;
  o.time = 250;
  o.sample_interval = 0.5;
  o.blocks = 10;
  const double phi = 0.02;
  const SampleResult r = sample_fluid(m, 3000, phi, 0.5, o, 5);
  const theory::Driving d{theory::DrivingModel::langevin, 0.0, 37.0, 1.0};
  const theory::EnergyBalance b(theory::Mixture{}, r.phi, theory::Restitution::uniform(0.9), d,
                                {r.chi[0].mean, r.chi[1].mean, r.chi[2].mean});
  const theory::SonineSummary s = theory::sonine_steady_state(b);
  REQUIRE(s.converged());
  INFO("sampler T_S " << r.T_S.mean << " +- " << r.T_S.error << ", T_L " << r.T_L.mean << " +- " << r.T_L.error
                      << "; Sonine " << s.T_S() << ", " << s.T_L() << "; Maxwellian " << s.maxwellian[0] << ", "
                      << s.maxwellian[1] << "; a2 sampler " << r.a2[0].mean << ", Sonine " << s.cumulants[0]);
  CHECK(within(r.T_S, s.T_S(), 3.0, 0.01));
  CHECK(within(r.T_L, s.T_L(), 3.0, 0.01));
  CHECK(r.T_S.error < 0.005 * r.T_S.mean);
  CHECK(r.a2[0].mean < 0.0);  // the Delta model's injection flattens the light species' distribution
}

TEST_CASE("equilibration detection on a run started at 10 T_b: the detected mean matches a 10x longer run", "[sim][sampler][timeseries]") {
  // Issue 17: started far from the steady state with no equilibration, the production's time series
  // is cut where it becomes stationary (core/statistics.hpp: the marginal-standard-error rule with the
  // statistical inefficiency); its mean lies within the errors of a 10x longer, equilibrated reference.
  const ModelParameters m = hot_start_model();
  SampleOptions hot;
  hot.equilibrate = 0;
  hot.time = 20;
  hot.sample_interval = 0.05;
  hot.blocks = 10;
  const SampleResult r = Sampler(hot_start(m, 31), hot).run();
  SampleOptions ref = hot;
  ref.equilibrate = 10;
  ref.time = 200;
  const SampleResult reference = sample_fluid(m, 400, 0.3, 0.5, ref, 32);
  const auto& e = r.temperature_series[2];
  const double t_eq = static_cast<double>(e.equilibration_index) * r.snapshot_interval;
  INFO("detected equilibration at t = " << t_eq << ", mean " << e.mean.mean << " +- " << e.mean.error << "; block mean "
                                         << r.T.mean << " +- " << r.T.error << "; reference " << reference.T.mean
                                         << " +- " << reference.T.error);
  CHECK(t_eq > 0.5);  // the relaxation takes a few 1/(2 gamma)
  CHECK(std::abs(e.mean.mean - reference.T.mean) <= 2.0 * std::hypot(e.mean.error, reference.T.error));
  // The block average keeps the transient: 10 % high, with a block error inflated by it (honest but
  // ten times less precise than the series' error after the cut).
  CHECK(std::abs(r.T.mean - reference.T.mean) > 3.0 * std::hypot(e.mean.error, reference.T.error));
  CHECK(e.mean.error < 0.25 * r.T.error);
  // On the equilibrated reference nothing (much) is cut.
  CHECK(reference.temperature_series[2].equilibration_index < reference.series.size() / 10);
}

TEST_CASE("synchronous and staggered kicks: the same steady state at the seed's parameters", "[sim][sampler][kicks]") {
  // Two schedules of the same bath (docs/sampler.md §3): the time-averaged temperatures, the
  // collision-route chi_ij and Z agree within errors (a second method for each). Snapshots
  // differ: with synchronous kicks every snapshot sees the system at one phase of the kick
  // cycle, so the snapshot temperature is off by a fraction of the kick's jump.
  ModelParameters m = seed_model();
  m.bath_interval = 0.01;
  const SampleOptions o = sample_options(2, 24, 12, 0.05);
  SampleResult r[2];
  for (int k = 0; k < 2; ++k) {
    m.kick_schedule = k == 0 ? KickSchedule::staggered : KickSchedule::synchronous;
    r[k] = sample_fluid(m, 800, 0.6, 0.5, o, 8);
  }
  auto agree = [](const Estimate& a, const Estimate& b) {
    INFO(a.mean << " +- " << a.error << " (staggered) vs " << b.mean << " +- " << b.error << " (synchronous)");
    CHECK(std::abs(a.mean - b.mean) < 4 * std::hypot(a.error, b.error));
    CHECK(a.error < 0.01 * std::abs(a.mean));  // precise enough to see a per-cent difference
  };
  INFO("T_S snapshot " << r[0].T_snapshot[0].mean << " (staggered), " << r[1].T_snapshot[0].mean
                         << " (synchronous: one phase of the kick cycle); time averages " << r[0].T_S.mean << ", " << r[1].T_S.mean);
  agree(r[0].T_S, r[1].T_S);
  agree(r[0].T_L, r[1].T_L);
  for (int p = 0; p < 3; ++p) agree(r[0].chi[p], r[1].chi[p]);
  agree(r[0].Z, r[1].Z);
}

TEST_CASE("bath interval: results converge as dt -> 0", "[sim][sampler][dt]") {
  // docs/sampler.md §3: the splitting error is O(gamma dt); at gamma dt = 0.32 the
  // temperature is visibly off, at gamma dt = 0.01 it agrees with gamma dt = 0.0025.
  ModelParameters m;
  m.alpha = {0.8, 0.8, 0.8};
  m.gamma = 0.1;
  m.bath_temperature = 25;
  SampleOptions o;
  o.equilibrate = 20;
  o.time = 60;
  o.sample_interval = 0.5;
  m.kick_schedule = GENERATE(KickSchedule::staggered, KickSchedule::synchronous);
  INFO("kick schedule " << to_string(m.kick_schedule));
  double T[3], err[3];
  const double dts[3] = {0.025, 0.1, 3.2};
  for (int k = 0; k < 3; ++k) {
    m.bath_interval = dts[k];
    const SampleResult r = sample_fluid(m, 800, 0.1, 0.5, o, 17);
    T[k] = r.T.mean;
    err[k] = r.T.error;
  }
  INFO("T(dt) = " << T[0] << " +- " << err[0] << ", " << T[1] << " +- " << err[1] << ", " << T[2] << " +- " << err[2]);
  CHECK(std::abs(T[1] - T[0]) < 4 * std::hypot(err[0], err[1]) + 0.01 * T[0]);
  CHECK(std::abs(T[2] - T[0]) > 4 * std::hypot(err[0], err[2]));
}

TEST_CASE("S1 crystal: chi_SS = 0, and stable at phi = 0.88, melts at phi = 0.78 (alpha = 1)", "[sim][sampler][s1]") {
  ModelParameters m;
  m.alpha = {1, 1, 1};
  m.bath_temperature = 25;
  m.bath_interval = 0.05;
  SampleOptions o;
  o.equilibrate = 0;
  o.time = 12;
  o.sample_interval = 1;
  o.blocks = 4;
  auto run = [&](double phi) {
    LatticeOptions l;
    l.N = 800;
    l.area_fraction = phi;
    Sampler s(Simulation(m, make_s1_crystal(m, l, 25.0, 3), 3), o);
    return s.run();
  };
  const SampleResult solid = run(0.88);
  CHECK(solid.F_S1.mean > 0.95);
  CHECK(solid.q4.mean > 0.9);
  CHECK(solid.chi[0].mean == 0.0);  // S-S pairs never touch in S1
  CHECK(solid.chi_contact[0].mean == 0.0);
  CHECK(solid.chi[2].mean > 0.0);
  const SampleResult liquid = run(0.78);
  CHECK(liquid.series.back().F_S1 < 0.1);
  CHECK(liquid.chi[0].mean > 0.0);
}

TEST_CASE("checkpoint and resume reproduce the uninterrupted run bit for bit", "[sim][sampler][checkpoint]") {
  ModelParameters m;
  m.bath_interval = 0.02;
  m.kick_schedule = GENERATE(KickSchedule::staggered, KickSchedule::synchronous);
  INFO("kick schedule " << to_string(m.kick_schedule));
  FluidOptions f;
  f.N = 400;
  f.area_fraction = 0.6;
  const Configuration c = make_fluid(m, f, 25.0, 31);
  SampleOptions o;
  o.equilibrate = 1;
  o.time = 4;
  o.sample_interval = 0.1;
  o.blocks = 4;
  o.checkpoint_every = 0.7;
  o.checkpoint_path = "granmix_sampler_test_uninterrupted.ckpt";
  Sampler uninterrupted(Simulation(m, c, 5), o);
  const SampleResult a = uninterrupted.run();

  o.checkpoint_path = "granmix_sampler_test_interrupted.ckpt";
  Sampler first(Simulation(m, c, 5), o);
  first.stop_after_checkpoints(3);  // "killed" after t = 2.1, inside the production phase
  CHECK_THROWS_AS(first.run(), SamplerInterrupted);
  Sampler resumed = Sampler::resume(o.checkpoint_path);
  CHECK(resumed.simulation().time() == Approx(2.1));
  const SampleResult b = resumed.run();
  std::remove("granmix_sampler_test_uninterrupted.ckpt");
  std::remove("granmix_sampler_test_interrupted.ckpt");

  CHECK(a.T_S.mean == b.T_S.mean);
  CHECK(a.T_L.error == b.T_L.error);
  CHECK(a.Z.mean == b.Z.mean);
  CHECK(a.chi_contact[2].mean == b.chi_contact[2].mean);
  CHECK(a.collisions == b.collisions);
  REQUIRE(a.series.size() == b.series.size());
  for (size_t k = 0; k < a.series.size(); ++k) CHECK(a.series[k].T == b.series[k].T);
  const Configuration ca = uninterrupted.simulation().configuration(), cb = resumed.simulation().configuration();
  CHECK(ca.x == cb.x);
  CHECK(ca.vx == cb.vx);
}

TEST_CASE("checkpoints with a valid checksum over mutated contents are refused, never trusted", "[sim][sampler][checkpoint][fuzz]") {
  // Structure-aware mutation fuzzer (fixed seed): flip bytes of the sampler's fields or of the
  // embedded simulation state, then recompute both checksums, so only the contents' checks
  // stand between a crafted file and the engine. Each case must resume (and hold no overlap)
  // or throw SimulationError / ParameterError.
  ModelParameters m;
  FluidOptions f;
  f.N = 60;
  f.area_fraction = 0.5;
  SampleOptions o;
  o.equilibrate = 0.2, o.time = 1, o.sample_interval = 0.1, o.blocks = 2, o.checkpoint_every = 0.5;
  o.checkpoint_path = "granmix_sampler_fuzz.ckpt";
  Sampler first(Simulation(m, make_fluid(m, f, 25.0, 3), 2), o);
  first.stop_after_checkpoints(2);
  CHECK_THROWS_AS(first.run(), SamplerInterrupted);
  std::string valid;
  {
    std::ifstream in(o.checkpoint_path, std::ios::binary);
    valid.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t inner_size = Sampler::resume(o.checkpoint_path).simulation().state().size();
  REQUIRE(valid.size() > inner_size + 8);
  const std::size_t inner_begin = valid.size() - 8 - inner_size;  // the state is the body's last string
  auto reseal = [&](std::string& file) {
    std::string inner = file.substr(inner_begin, inner_size);
    const std::uint64_t h_inner = granmix::fnv1a(std::string_view(inner).substr(0, inner.size() - 8));
    std::memcpy(&inner[inner.size() - 8], &h_inner, 8);
    file.replace(inner_begin, inner_size, inner);
    const std::uint64_t h = granmix::fnv1a(std::string_view(file).substr(0, file.size() - 8));
    std::memcpy(&file[file.size() - 8], &h, 8);
  };
  std::uint64_t state = 99;
  auto next = [&state] { return state = state * 6364136223846793005ULL + 1442695040888963407ULL, state >> 33; };
  const char* env = std::getenv("GRANMIX_FUZZ_CASES");
  const int cases = env ? std::max(1, std::atoi(env)) : 400;
  int refused = 0, resumed = 0;
  for (int k = 0; k < cases; ++k) {
    std::string file = valid;
    const std::size_t span = valid.size() - 8 - 8;  // never the stored checksums themselves
    for (int flips = 1 + static_cast<int>(next() % 3); flips > 0; --flips) {
      std::size_t at = next() % span;
      if (at >= inner_begin + inner_size - 8 && at < inner_begin + inner_size) at = inner_begin;  // the inner checksum
      file[at] = static_cast<char>(next() & 0xff);
    }
    reseal(file);
    { std::ofstream(o.checkpoint_path, std::ios::binary) << file; }
    try {
      Sampler s = Sampler::resume(o.checkpoint_path);
      s.simulation().check_no_overlaps();
      ++resumed;
    } catch (const SimulationError&) {
      ++refused;
    } catch (const granmix::ParameterError&) {
      ++refused;
    } catch (const granmix::InputError&) {  // a bad file: exit 2, as any bad input
      ++refused;
    }
  }
  std::remove(o.checkpoint_path.c_str());
  CHECK(refused + resumed == cases);
  CHECK(refused > cases / 10);
}

// ---- Run lengths chosen by the data (--target-error, docs/sampler.md §6a) ----

TEST_CASE("targeted runs: errors are honest over 60 seeds, and the run stops at the target", "[sim][sampler][target]") {
  // Issue 17's done-when at a small size: independent runs of one point, each stopped by the
  // rule at 1 % on T_S, T_L and chi_ij. The spread of their T_S (and chi_LL) means must match
  // the errors they report within 30 %, and every run must report reaching its target. Sixty
  // runs, not the twenty: the sample standard deviation of 20 values is itself uncertain
  // by ~16 %, so 30 % would be a 2-sigma test that a change of trajectories at round-off can
  // fail by chance (measured: four sets of 20 seeds gave 1.32, 1.08, 0.95, 1.16; all 80, 1.13).
  // With 60 the spread is known to ~9 %.
  const ModelParameters m = seed_model();
  SampleOptions o = sample_options(0.5, 2, 4, 0.05);
  o.target_error.fill(0.01);
  o.max_time = 200;
  std::vector<double> TS, TS_err, chi, chi_err, production;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const SampleResult r = sample_fluid(m, 200, 0.5, 0.5, o, 100 + seed);
    REQUIRE(r.target.active);
    CHECK(r.target.reached);
    for (int k = 0; k < 5; ++k) CHECK(r.target.relative_error[k] <= 0.01);
    CHECK(r.target.blocks_used >= 4);
    TS.push_back(r.T_S.mean), TS_err.push_back(r.T_S.error);
    chi.push_back(r.chi[2].mean), chi_err.push_back(r.chi[2].error);
    production.push_back(r.production_end - r.production_start);
  }
  auto spread = [](const std::vector<double>& v) {
    double mean = 0, ss = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    for (double x : v) ss += (x - mean) * (x - mean);
    return std::sqrt(ss / static_cast<double>(v.size() - 1));
  };
  auto rms = [](const std::vector<double>& v) {
    double ss = 0;
    for (double x : v) ss += x * x;
    return std::sqrt(ss / static_cast<double>(v.size()));
  };
  INFO("T_S spread " << spread(TS) << " vs reported " << rms(TS_err) << "; chi_LL spread " << spread(chi)
                     << " vs reported " << rms(chi_err) << "; production " << production.front() << " ...");
  CHECK(spread(TS) == Approx(rms(TS_err)).epsilon(0.3));
  CHECK(spread(chi) == Approx(rms(chi_err)).epsilon(0.3));
  // The rule chose the length: longer than the minimum --time, and not the same for every seed.
  CHECK(*std::max_element(production.begin(), production.end()) > o.time);
}

TEST_CASE("targeted run from 10 T_b: the detected equilibration keeps the mean within its error of a long run", "[sim][sampler][target]") {
  const ModelParameters m = hot_start_model();
  SampleOptions hot = sample_options(0, 4, 8, 0.05);  // no equilibration: the rule must find the transient
  hot.target_error = {0.006, 0.006, 0, 0, 0};
  hot.max_time = 100;
  const SampleResult r = Sampler(hot_start(m, 41), hot).run();
  const SampleOptions ref = sample_options(10, 200, 10, 0.05);
  const SampleResult reference = sample_fluid(m, 400, 0.3, 0.5, ref, 42);
  INFO("equilibration found at " << r.target.equilibration_time << "; T_S " << r.T_S.mean << " +- " << r.T_S.error
                                 << " vs reference " << reference.T_S.mean << " +- " << reference.T_S.error);
  CHECK(r.target.reached);
  CHECK(r.target.equilibration_time > 0.5);  // the relaxation takes a few 1/(2 gamma)
  for (int s = 0; s < 2; ++s) {
    const Estimate& e = s == 0 ? r.T_S : r.T_L;
    const Estimate& ref_e = s == 0 ? reference.T_S : reference.T_L;
    CHECK(std::abs(e.mean - ref_e.mean) <= 2.5 * std::hypot(e.error, ref_e.error));
  }
}

TEST_CASE("targeted runs: max-time ends a run that cannot reach its target, and resume is bit-identical", "[sim][sampler][target][checkpoint]") {
  ModelParameters m;
  FluidOptions f;
  f.N = 300;
  f.area_fraction = 0.5;
  const Configuration c = make_fluid(m, f, 25.0, 7);
  SampleOptions o = sample_options(0.5, 1, 4, 0.05);
  o.target_error = {0.0005, 0.0005, 0.002, 0, 0};  // unreachable within max_time
  o.max_time = 3;
  o.checkpoint_every = 0.6;
  o.checkpoint_path = "granmix_target_uninterrupted.ckpt";
  Sampler uninterrupted(Simulation(m, c, 9), o);
  const SampleResult a = uninterrupted.run();
  CHECK_FALSE(a.target.reached);
  CHECK(a.production_end - a.production_start == Approx(3.0));
  CHECK(a.blocks == 12);
  o.checkpoint_path = "granmix_target_interrupted.ckpt";
  Sampler first(Simulation(m, c, 9), o);
  first.stop_after_checkpoints(4);  // t = 2.4: past the minimum time, while the rule is extending
  CHECK_THROWS_AS(first.run(), SamplerInterrupted);
  const SampleResult b = Sampler::resume(o.checkpoint_path).run();
  std::remove("granmix_target_uninterrupted.ckpt");
  std::remove("granmix_target_interrupted.ckpt");
  CHECK(a.T_S.mean == b.T_S.mean);
  CHECK(a.T_S.error == b.T_S.error);
  CHECK(a.chi[2].mean == b.chi[2].mean);
  CHECK(a.target.equilibration_time == b.target.equilibration_time);
  CHECK(a.blocks == b.blocks);
  CHECK(a.collisions == b.collisions);
  // Bad targets are named.
  SampleOptions bad = o;
  bad.target_error[3] = 1.5;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("target-error (chi_LS) = 1.5"));
  bad = o;
  bad.max_time = 0.5;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("max-time"));
}

TEST_CASE("time-averaged temperatures: exact between events, agree with the snapshots, smaller errors", "[sim][sampler][estimator]") {
  // Issue 17 item 2: T_i from the engine's kinetic-energy integral (exact between events).
  // (1) Elastic, no bath: the total K is conserved (the species exchange energy), so every
  // interval average of the total equals the instantaneous T.
  {
    ModelParameters m;
    m.alpha = {1, 1, 1};
    m.gamma = 0;
    const SampleOptions o = sample_options(0.2, 2, 4, 0.1);
    const SampleResult r = sample_fluid(m, 400, 0.6, 0.5, o, 3);
    REQUIRE(r.series.size() == 20);
    const double NS = static_cast<double>(r.N_S), NL = static_cast<double>(r.N_L);
    for (const auto& row : r.series)
      CHECK((NS * row.T_S_time_average + NL * row.T_L_time_average) / (NS + NL) == Approx(row.T).epsilon(1e-10));
    CHECK(r.T.mean == Approx(r.T_snapshot[2].mean).epsilon(1e-10));
  }
  // (2) With the bath (seed's alpha): both estimators of the same run agree within errors, and
  // at a snapshot interval longer than the correlation time the time average is the more
  // precise one (it sees every instant, the snapshots one per interval).
  const ModelParameters m = seed_model();
  SampleOptions o = sample_options(2, 60, 12, 1.0);
  const SampleResult r = sample_fluid(m, 300, 0.5, 0.5, o, 8);
  for (int s = 0; s < 2; ++s) {
    const Estimate& t = s == 0 ? r.T_S : r.T_L;
    const Estimate& snap = r.T_snapshot[s];
    INFO("species " << s << ": time average " << t.mean << " +- " << t.error << ", snapshots " << snap.mean << " +- " << snap.error);
    CHECK(std::abs(t.mean - snap.mean) <= 3.0 * snap.error);
    CHECK(t.error < 0.8 * snap.error);
  }
}
