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
