// workflows::run_diagnostics: the warnings a finished run gives about itself.
#include <catch2/catch.hpp>

#include <algorithm>

#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/sampler.hpp"
#include "granmix/workflows/diagnostics.hpp"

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
