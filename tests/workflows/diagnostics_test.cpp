// workflows::run_diagnostics: the warnings a finished run gives about itself.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/sampler.hpp"
#include "granmix/sim/dsmc.hpp"
#include "granmix/workflows/diagnostics.hpp"
#include "granmix/workflows/records.hpp"

using namespace granmix;

namespace {
bool has(const std::vector<workflows::RunDiagnostic>& d, const std::string& key) {
  return std::any_of(d.begin(), d.end(), [&](const auto& x) { return x.key == key; });
}
sim::SampleResult run(const sim::ModelParameters& m, double T0, double equilibrate, double time, std::uint64_t seed,
                      double xs = 0.5) {
  sim::FluidOptions f;
  f.N = 400;
  f.small_fraction = xs;
  f.area_fraction = 0.5;
  sim::SampleOptions o;
  o.equilibrate = equilibrate;
  o.time = time;
  o.sample_interval = time / 200;
  return sim::Sampler(sim::Simulation(m, sim::make_fluid(m, f, T0, seed), seed), o).run();
}
}  // namespace

TEST_CASE("an equilibrated run without bath or losses gives no equilibration warning", "[workflows][diagnostics]") {
  // alpha = 1, gamma = 0: T is a constant of the motion, so its series is round-off. The
  // detector used to read that round-off drift as a transient and warned on every such run.
  sim::ModelParameters m;
  m.alpha = {1, 1, 1};
  m.gamma = 0;
  m.bath_temperature = 25;
  const std::uint64_t seed = GENERATE(1, 2, 3);
  const double xs = GENERATE(0.5, 0.0);  // a mixture; one component (T_L = T: round-off too)
  const auto r = run(m, 25, 20, 20, seed, xs);
  double lo = r.series.front().T, hi = lo;
  for (const auto& row : r.series) lo = std::min(lo, row.T), hi = std::max(hi, row.T);
  REQUIRE(hi - lo < 1e-9 * hi);  // T conserved: the case this test is about
  const auto d = workflows::run_diagnostics(r, m);
  for (const auto& x : d) INFO(x.key << ": " << x.message);
  CHECK_FALSE(has(d, "equilibration_warning"));
}

TEST_CASE("a bath run started at 10 T_b without equilibration is flagged as still relaxing", "[workflows][diagnostics]") {
  sim::ModelParameters m;
  m.alpha = {0.9, 0.9, 0.9};
  m.bath_temperature = 25;
  m.bath_interval = 0.005;
  const auto d = workflows::run_diagnostics(run(m, 250, 0, 4, 5), m);
  REQUIRE(has(d, "equilibration_warning"));
  const auto w = std::find_if(d.begin(), d.end(), [](const auto& x) { return x.key == "equilibration_warning"; });
  CHECK(w->message.rfind("T was still relaxing", 0) == 0);
}

TEST_CASE("errors from too little data are flagged, and a long run's correlation time is the exact 1/(2 gamma)",
          "[workflows][diagnostics]") {
  // At alpha = 1 collisions conserve the kinetic energy and only the bath changes it: each kick maps
  // E to decay^2 E + (noise with mean independent of E), so the total kinetic energy (and T) relaxes
  // with the exact rate 2 gamma whatever the collisions do: its correlation time is 1/(2 gamma).
  sim::ModelParameters m;
  m.alpha = {1, 1, 1};
  m.gamma = 1;
  m.bath_temperature = 25;
  auto sampled = [&](double time, int blocks, std::uint64_t seed) {
    sim::FluidOptions f;
    f.N = 400;
    f.area_fraction = 0.5;
    sim::SampleOptions o;
    o.equilibrate = 2;
    o.time = time;
    o.blocks = blocks;
    o.sample_interval = 0.05;
    return sim::Sampler(sim::Simulation(m, sim::make_fluid(m, f, 25, seed), seed), o).run();
  };
  const double exact_tau = 1.0 / (2.0 * m.gamma);
  // 4 time units in 10 blocks: blocks of 0.4 < one correlation time, ~4 independent samples.
  const auto short_run = sampled(4, 10, 3);
  CHECK(has(workflows::run_diagnostics(short_run, m), "error_warning"));
  // 300 time units in 10 blocks: blocks of 60 correlation times, ~300 independent samples.
  const auto long_run = sampled(300, 10, 3);
  const auto d = workflows::run_diagnostics(long_run, m);
  for (const auto& x : d) INFO(x.key << ": " << x.message);
  CHECK_FALSE(has(d, "error_warning"));
  const auto& T = long_run.temperature_series[2];
  const double tau = 0.5 * (T.statistical_inefficiency - 1.0) * long_run.snapshot_interval;
  CHECK(tau == Approx(exact_tau).epsilon(0.3));  // seeds 1-5: 0.39-0.52 (the sum stops at the first zero)
  // The short run's estimate is the low one the warning allows for (it never says more than it should).
  const auto& Ts = short_run.temperature_series[2];
  CHECK(0.5 * (Ts.statistical_inefficiency - 1.0) * short_run.snapshot_interval < 1.2 * exact_tau);
}

TEST_CASE("a DSMC run's errors from too little data are flagged, and its correlation time is the exact 1/(2 gamma)",
          "[workflows][diagnostics][dsmc]") {
  // The DSMC's T obeys the same law at alpha = 1 (collisions conserve the kinetic energy, the bath
  // relaxes it at 2 gamma exactly): the correlation time of T is 1/(2 gamma) for any density.
  auto run = [](double time, int blocks, std::uint64_t seed) {
    sim::DsmcOptions o;
    o.mixture.size_ratio = 0.476;
    o.restitution = Restitution::uniform(1.0);
    o.gamma = 1.0;
    o.bath_temperature = 25.0;
    o.area_fraction = 0.1;
    o.chi = {1.0, 1.0, 1.0};
    o.particles = 2000;
    o.equilibrate = 2.0;
    o.time = time;
    o.blocks = blocks;
    o.seed = seed;
    return sim::Dsmc(o).run();
  };
  const double exact_tau = 0.5;
  // 4 time units in 10 blocks: blocks of 0.4 < one correlation time. The reason for the warning: over
  // 20 seeds the spread of T_S is well above its block error (measured: 2.0 at alpha = 0.94).
  std::vector<double> means, errors;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto r = run(4, 10, seed);
    INFO("seed " << seed);
    CHECK(has(workflows::dsmc_diagnostics(r), "error_warning"));
    means.push_back(r.T_S.mean);
    errors.push_back(r.T_S.error);
  }
  const Estimate spread = mean_and_standard_error(means);
  const double sd = spread.error * std::sqrt(static_cast<double>(means.size()));
  const double mean_error = std::accumulate(errors.begin(), errors.end(), 0.0) / static_cast<double>(errors.size());
  CHECK(sd > 1.3 * mean_error);
  // 200 time units in 10 blocks: blocks of 40 correlation times.
  const auto long_run = run(200, 10, 3);
  const auto d = workflows::dsmc_diagnostics(long_run);
  for (const auto& x : d) INFO(x.key << ": " << x.message);
  CHECK_FALSE(has(d, "error_warning"));
  CHECK(long_run.correlation_time[2] == Approx(exact_tau).epsilon(0.3));
  // summary.json carries the judgement and the numbers behind it.
  const auto j = workflows::dsmc_summary(run(4, 10, 1));
  CHECK(j.contains("error_warning"));
  CHECK(j["timeseries"]["T"]["effective_samples"].get<double>() < workflows::kMinEffectiveSamples);
}
