// Tests of sim-lite/src/simulation.cpp: conservation laws, no overlaps,
// determinism, exact state round trip, input errors.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "granmix/core/files.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/simulation.hpp"
#include "engine/testing.hpp"

using namespace granmix::sim;

namespace {
struct Totals {
  double px = 0, py = 0, energy = 0, momentum_scale = 0;
};
Totals totals(const Configuration& c, const ModelParameters& m) {
  Totals t;
  for (size_t i = 0; i < c.size(); ++i) {
    const double mass = m.mass(c.species[i]);
    t.px += mass * c.vx[i];
    t.py += mass * c.vy[i];
    t.energy += 0.5 * mass * (c.vx[i] * c.vx[i] + c.vy[i] * c.vy[i]);
    t.momentum_scale += mass * std::hypot(c.vx[i], c.vy[i]);
  }
  return t;
}
Configuration dense_fluid(const ModelParameters& m, std::size_t N, double phi, std::uint64_t seed) {
  FluidOptions o;
  o.N = N;
  o.area_fraction = phi;
  return make_fluid(m, o, m.bath_temperature, seed);
}

ModelParameters elastic_without_bath() {
  ModelParameters m;
  m.alpha = {1, 1, 1};
  m.gamma = 0;
  return m;
}

// Runs an elastic simulation without bath for `steps` time units, checking at each that no disks
// overlap and that momentum and energy are conserved to round-off.
void run_conserving(Simulation& sim, const ModelParameters& m, int steps) {
  const Totals t0 = totals(sim.configuration(), m);
  for (int k = 1; k <= steps; ++k) {
    REQUIRE_NOTHROW(sim.run_until(sim.time() + 1.0));
    REQUIRE_NOTHROW(sim.check_no_overlaps());
    const Totals t = totals(sim.configuration(), m);
    CHECK(std::abs(t.px - t0.px) < 1e-12 * t0.momentum_scale);
    CHECK(std::abs(t.py - t0.py) < 1e-12 * t0.momentum_scale);
    CHECK(t.energy == Approx(t0.energy).epsilon(1e-11));
  }
}
}  // namespace

TEST_CASE("elastic dynamics without bath conserve energy and momentum and never overlap", "[sim][conservation]") {
  const ModelParameters m = elastic_without_bath();
  Simulation sim(m, dense_fluid(m, 600, 0.7, 5), 1);
  run_conserving(sim, m, 10);
  CHECK(sim.statistics().total_collisions() > 100000);
  CHECK(sim.statistics().guarded_elastic == 0);
}

TEST_CASE("event stamps normalized every 300 events across 2^32: the dynamics stay exact", "[sim][conservation]") {
  // engine.hpp, normalize_stamps: with a horizon of 300 events (~0.5 per particle) most
  // predictions are remade at every normalization and the stamps wrap every ~1.4e7 events; a
  // stale event judged current would collide a pair away from contact (the engine then stops).
  const ModelParameters m = elastic_without_bath();
  Simulation sim(m, dense_fluid(m, 600, 0.7, 5), 1);
  testing::EngineAccess::set_event_stamps(sim, 0xFFFF0000u, 300);
  run_conserving(sim, m, 5);
  CHECK(sim.statistics().total_collisions() > 50000);
  CHECK_THROWS_AS(testing::EngineAccess::set_event_stamps(sim, 0, 0), granmix::ParameterError);
}

TEST_CASE("inelastic free cooling conserves momentum and loses energy", "[sim][conservation]") {
  ModelParameters m;
  m.alpha = {0.8, 0.8, 0.8};
  m.gamma = 0;
  const Configuration c = dense_fluid(m, 600, 0.5, 6);
  Simulation sim(m, c, 2);
  const Totals t0 = totals(sim.configuration(), m);
  double previous = t0.energy;
  for (int k = 1; k <= 5; ++k) {
    sim.run_until(0.2 * k);
    REQUIRE_NOTHROW(sim.check_no_overlaps());
    const Totals t = totals(sim.configuration(), m);
    CHECK(std::abs(t.px - t0.px) < 1e-12 * t0.momentum_scale);
    CHECK(std::abs(t.py - t0.py) < 1e-12 * t0.momentum_scale);
    CHECK(t.energy < previous);
    previous = t.energy;
  }
}

TEST_CASE("the same seed gives the same trajectory bit for bit, and another seed does not", "[sim][determinism]") {
  ModelParameters m;  // bath on: the random kicks matter
  m.bath_interval = 0.02;
  m.kick_schedule = GENERATE(KickSchedule::staggered, KickSchedule::synchronous);
  INFO("kick schedule " << to_string(m.kick_schedule));
  const Configuration c = dense_fluid(m, 400, 0.6, 9);
  auto run = [&](std::uint64_t seed) {
    Simulation sim(m, c, seed);
    sim.run_until(3.0);
    return sim.configuration();
  };
  const Configuration a = run(42), b = run(42), d = run(43);
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.vx == b.vx);
  CHECK(a.vy == b.vy);
  CHECK(a.vx != d.vx);
}

TEST_CASE("every pair scan gives the same trajectory bit for bit", "[sim][determinism]") {
  // The compacting scan (scalar or with the vector first pass, engine/vector_pair_scan.hpp) is
  // the fast path, the branching one the reference (docs/sampler.md §2). Elastic without bath, inelastic with it, and a thick
  // list shell so long lists overflow the compacting scan's hit buffer.
  struct Case {
    const char* name;
    double alpha, gamma, shell;
  };
  for (const Case& k : {Case{"elastic", 1.0, 0.0, 0.0}, Case{"bath", 0.9, 1.0, 0.0}, Case{"long lists", 1.0, 0.0, 2.0}}) {
    INFO(k.name);
    ModelParameters m;
    m.alpha = {k.alpha, k.alpha, k.alpha};
    m.gamma = k.gamma;
    const Configuration c = dense_fluid(m, 500, 0.78, 12);
    auto run = [&](testing::PairScan scan) {
      Simulation sim(m, c, 5);
      if (k.shell > 0) sim.set_list_shell(k.shell);
      testing::EngineAccess::set_pair_scan(sim, scan);
      sim.run_until(2.0);
      return std::make_pair(sim.configuration(), sim.statistics().total_collisions());
    };
    const auto [a, na] = run(testing::PairScan::branching);
    CHECK(na > 10000);
    for (const auto scan : {testing::PairScan::compacting, testing::PairScan::vector, testing::PairScan::automatic}) {
      INFO("scan " << static_cast<int>(scan));
      const auto [b, nb] = run(scan);
      CHECK(na == nb);
      CHECK(a.x == b.x);
      CHECK(a.y == b.y);
      CHECK(a.vx == b.vx);
      CHECK(a.vy == b.vy);
    }
  }
}

TEST_CASE("the engine's memory knobs change no event: the same trajectory bit for bit", "[sim][determinism]") {
  // engine/testing.hpp: prefetches (neighbours, the next events' records, a collision's calendar
  // links behind both predictions) only change when memory is asked for, never what is computed;
  // the lazy-deletion calendar (N = 500 is far below its size test) orders the same events.
  using Knob = void (*)(Simulation&);
  struct Case {
    const char* name;
    Knob off;
  };
  const Case cases[] = {
      {"neighbour prefetch", [](Simulation& s) { testing::EngineAccess::set_neighbour_prefetch(s, 0); }},
      {"neighbour prefetch forced", [](Simulation& s) { testing::EngineAccess::set_neighbour_prefetch(s, 1); }},
      {"upcoming records", [](Simulation& s) { testing::EngineAccess::set_upcoming_prefetch(s, false); }},
      {"calendar links forced", [](Simulation& s) { testing::EngineAccess::set_calendar_prefetch(s, 1); }},
      {"lazy calendar", [](Simulation& s) { testing::EngineAccess::set_lazy_calendar(s, 1); }},
      {"neighbours ahead", [](Simulation& s) { testing::EngineAccess::set_neighbour_prefetch_ahead(s, 1); }},
      // The event stamps started 4096 events below 2^32: stale events judged the same across the wrap.
      {"stamps across 2^32",
       [](Simulation& s) { testing::EngineAccess::set_event_stamps(s, 0xFFFFF000u, (std::uint32_t{1} << 30) - 1); }},
      {"lazy calendar looking ahead", [](Simulation& s) {
         testing::EngineAccess::set_lazy_calendar(s, 1);
         testing::EngineAccess::set_calendar_prefetch(s, 1);
       }},
  };
  for (const double alpha : {1.0, 0.9}) {
    ModelParameters m;
    m.alpha = {alpha, alpha, alpha};
    m.gamma = alpha < 1.0 ? 1.0 : 0.0;
    const Configuration c = dense_fluid(m, 500, 0.78, 21);
    Simulation reference(m, c, 8);
    reference.run_until(1.5);
    const Configuration a = reference.configuration();
    for (const Case& k : cases) {
      INFO(k.name << ", alpha " << alpha);
      Simulation sim(m, c, 8);
      k.off(sim);
      sim.run_until(1.5);
      const Configuration b = sim.configuration();
      CHECK(sim.statistics().total_collisions() == reference.statistics().total_collisions());
      CHECK(reference.statistics().total_collisions() > 10000);
      CHECK(a.x == b.x);
      CHECK(a.y == b.y);
      CHECK(a.vx == b.vx);
      CHECK(a.vy == b.vy);
    }
  }
}

TEST_CASE("a saved state restores the run exactly", "[sim][checkpoint]") {
  ModelParameters m;
  m.alpha = {0.9, 0.9, 0.9};
  m.bath_interval = 0.02;
  m.kick_schedule = GENERATE(KickSchedule::staggered, KickSchedule::synchronous);
  INFO("kick schedule " << to_string(m.kick_schedule));
  const Configuration c = dense_fluid(m, 400, 0.6, 10);
  Simulation reference(m, c, 77);
  reference.run_until(1.0);
  reference.resynchronize();
  const std::string saved = reference.state();
  reference.run_until(3.0);
  Simulation restored = Simulation::from_state(saved);
  CHECK(restored.time() == 1.0);
  restored.run_until(3.0);
  const Configuration a = reference.configuration(), b = restored.configuration();
  CHECK(a.x == b.x);
  CHECK(a.vy == b.vy);
  CHECK(reference.statistics().total_collisions() == restored.statistics().total_collisions());
  // A corrupted state is refused.
  std::string broken = saved;
  broken[broken.size() / 2] ^= 0x5a;
  CHECK_THROWS_WITH(Simulation::from_state(broken), Catch::Contains("checksum"));
  // A resealed state whose particle holds a kick five dt ahead (or, synchronous, another kick
  // index than the rest) is refused, not run: the last particle record's kick index, at 32
  // bytes into the record (x, y, vx, vy; then kick index, id, a former counter (0), species: 49 bytes).
  std::string crafted = saved;
  const std::size_t record = crafted.size() - 8 - 49, at = record + 32;
  std::uint64_t kick_index;
  std::memcpy(&kick_index, &crafted[at], 8);
  kick_index += 5;
  std::memcpy(&crafted[at], &kick_index, 8);
  const std::uint64_t h = granmix::fnv1a(std::string_view(crafted).substr(0, crafted.size() - 8));
  std::memcpy(&crafted[crafted.size() - 8], &h, 8);
  CHECK_THROWS_WITH(Simulation::from_state(crafted), Catch::Contains("next kick") && Catch::Contains("within one dt"));
  // A state saved without resynchronize() holds positions wrapped into the box: still valid.
  reference.run_until(3.5);
  CHECK_NOTHROW(Simulation::from_state(reference.state()));
  // A start at a negative time (a start file's Time= key) is refused: the calendar orders times
  // by their bit patterns, valid for t >= 0 only (a run from t = -1 had overlapping disks by -0.3).
  Configuration early = c;
  early.time = -1.0;
  CHECK_THROWS_WITH(Simulation(m, early, 77), Catch::Contains("start time = -1") && Catch::Contains("[0, inf)"));
}

TEST_CASE("synchronous kicks: the batched prediction gives the events of the one-by-one prediction", "[sim][kicks]") {
  // docs/sampler.md §3: a synchronous kick re-predicts every particle in one pass that tests
  // each listed pair once; the reference path predicts each particle on its own (the
  // prediction of every other event). Up to the first kick both runs are the same code.
  ModelParameters m;
  m.alpha = {0.9, 0.9, 0.9};
  m.bath_interval = 0.02;
  m.kick_schedule = KickSchedule::synchronous;
  for (double phi : {0.3, 0.78}) {
    INFO("phi " << phi);
    const Configuration c = dense_fluid(m, 500, phi, 14);
    Simulation batched(m, c, 3), reference(m, c, 3);
    testing::EngineAccess::set_batched_kick_prediction(reference, false);
    batched.run_until(m.bath_interval);  // the first kick, at exactly dt, is processed
    reference.run_until(m.bath_interval);
    CHECK(batched.statistics().kicks == 500);
    CHECK(reference.statistics().kicks == 500);
    const auto a = testing::EngineAccess::pending_events(batched), b = testing::EngineAccess::pending_events(reference);
    REQUIRE(a.size() == b.size());
    int collisions = 0, same_partner = 0, close_time = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      collisions += a[k].partner >= 0;
      same_partner += a[k].partner == b[k].partner;
      close_time += std::abs(a[k].time - b[k].time) <= 1e-12 * m.bath_interval;
    }
    CHECK(collisions > 100);  // the test sees collisions, not only the next kicks
    CHECK(same_partner == 500);
    CHECK(close_time == 500);
    // And the batched run goes on without overlaps (the reference run's trajectory diverges
    // from it at round-off, chaotically, so only the batched one is checked).
    batched.run_until(2.0);
    const Configuration end = batched.configuration();
    double worst = 0.0;
    for (std::size_t i = 0; i < end.size(); ++i)
      for (std::size_t j = i + 1; j < end.size(); ++j) {
        double dx = std::abs(end.x[i] - end.x[j]), dy = std::abs(end.y[i] - end.y[j]);
        dx = std::min(dx, end.Lx - dx);
        dy = std::min(dy, end.Ly - dy);
        const double sigma = m.contact_distance(end.species[i], end.species[j]);
        worst = std::max(worst, (sigma - std::hypot(dx, dy)) / sigma);
      }
    CHECK(worst < 1e-9);
    const auto kicks = batched.statistics().kicks;  // 99 or 100 kicks (t = 2.0 = 100 dt at round-off)
    CHECK(kicks % 500 == 0);  // every kick kicks everyone
    CHECK(kicks >= 500 * 99);
    CHECK(kicks <= 500 * 100);
  }
}

TEST_CASE("bad configurations and parameters are refused", "[sim][errors]") {
  ModelParameters m;
  Configuration c;
  c.Lx = c.Ly = 10;
  c.species = {kLarge};
  c.x = {1};
  c.y = {1};
  c.vx = {0};
  c.vy = {0};
  CHECK_THROWS_WITH(Simulation(m, c, 1), Catch::Contains("N = 1") && Catch::Contains("[2, inf)"));
  c.species = {kLarge, kLarge};
  c.x = {1, 1.5};
  c.y = {1, 1};
  c.vx = {0, 0};
  c.vy = {0, 0};
  CHECK_THROWS_WITH(Simulation(m, c, 1), Catch::Contains("overlap") && Catch::Contains("particles 0 and 1"));
  m.alpha = {1.2, 1.2, 1.2};
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("alpha = 1.2") && Catch::Contains("(0, 1]"));
  ModelParameters ok;
  ok.bath_interval = 0;
  CHECK_THROWS_WITH(ok.validate(), Catch::Contains("dt = 0"));
  CHECK_THROWS_WITH(parse_kick_schedule("global"), Catch::Contains("kick-schedule") && Catch::Contains("global") &&
                                                       Catch::Contains("staggered or synchronous"));
  CHECK(parse_kick_schedule(to_string(KickSchedule::synchronous)) == KickSchedule::synchronous);
  CHECK(parse_kick_schedule(to_string(KickSchedule::staggered)) == KickSchedule::staggered);
}

TEST_CASE("Delta model: one collision follows g'.n = -alpha g.n + 2 Delta and its energy formula", "[sim][delta]") {
  // Two disks head-on along x (docs/kinetic-theory.md Eq. 40): the normal relative velocity
  // after the collision is -alpha (g.n) + 2 Delta, momentum is conserved, and the energy changes by
  // (m_SL / 2) [(g'.n)^2 - (g.n)^2], m_SL the reduced mass.
  ModelParameters m;
  m.alpha = {0.8, 0.8, 0.8};
  m.gamma = 0;
  m.delta = 0.6;
  Configuration c;
  c.Lx = c.Ly = 20;
  c.species = {0, 1};
  c.x = {5.0, 8.0};
  c.y = {10.0, 10.0};
  c.vx = {1.0, -0.5};
  c.vy = {0.0, 0.0};
  Simulation sim(m, c, 1);
  const Totals t0 = totals(sim.configuration(), m);
  sim.run_until(3.0);
  REQUIRE(sim.statistics().total_collisions() == 1);
  const Configuration after = sim.configuration();
  const double gn_before = c.vx[0] - c.vx[1];        // approaching: 1.5 along +x (S behind L)
  const double gn_after = after.vx[0] - after.vx[1];  // separating
  CHECK(gn_after == Approx(-(0.8 * gn_before + 2.0 * 0.6)).epsilon(1e-13));
  const Totals t1 = totals(after, m);
  CHECK(std::abs(t1.px - t0.px) < 1e-14);
  const double mS = m.mass(0), mL = m.mass(1), mred = mS * mL / (mS + mL);
  CHECK(t1.energy - t0.energy == Approx(0.5 * mred * (gn_after * gn_after - gn_before * gn_before)).epsilon(1e-12));
  // The statistics book the same energy, split between the two partners.
  const auto& loss = sim.statistics().energy_loss;
  CHECK(-(loss[1] + loss[2]) == Approx(t1.energy - t0.energy).epsilon(1e-12));
}

TEST_CASE("Delta model without a bath: the booked collision losses are the kinetic energy change", "[sim][delta][conservation]") {
  ModelParameters m;
  m.alpha = {0.85, 0.85, 0.85};
  m.gamma = 0;
  m.delta = 1.0;
  const Configuration c = dense_fluid(m, 400, 0.4, 12);
  Simulation sim(m, c, 3);
  const Totals t0 = totals(sim.configuration(), m);
  sim.run_until(2.0);
  const Totals t1 = totals(sim.configuration(), m);
  double booked = 0.0;
  for (double l : sim.statistics().energy_loss) booked += l;
  CHECK(sim.statistics().total_collisions() > 10000);
  CHECK(t0.energy - t1.energy == Approx(booked).epsilon(1e-9));
  CHECK(std::abs(t1.px - t0.px) < 1e-11 * t0.momentum_scale);
  // No inelastic collapse: every collision separates the pair at >= 2 Delta, the guard never acts.
  CHECK(sim.statistics().guarded_elastic == 0);
  REQUIRE_NOTHROW(sim.check_no_overlaps());
}

TEST_CASE("long runs: no overlap, energy and momentum closed to round-off", "[sim][conservation][long]") {
  // Issue 16's long-run integrity check. GRANMIX_LONG_RUN=1 (CI runs it once, .ci/run) asks
  // 1e8 collisions per case; the default run asks 2e6. Three cases: the seed's fluid at
  // phi = 0.8 with its bath (alpha = 0.94), the S1 crystal at 0.86 with the bath, and the same
  // crystal elastic without a bath, where kinetic energy and momentum are conserved exactly
  // (every collision conserves both; only round-off accumulates: a random walk of ~1e-16 per
  // collision, so 1e8 collisions may drift ~1e-12 relative).
  const char* env = std::getenv("GRANMIX_LONG_RUN");
  const double target = env && std::string(env) == "1" ? 1e8 : 2e6;
  struct Case {
    const char* name;
    bool crystal;
    double alpha, gamma;
  };
  for (const Case k : {Case{"fluid 0.8, bath", false, 0.94, 1.0}, Case{"S1 0.86, bath", true, 0.94, 1.0},
                       Case{"S1 0.86, elastic, no bath", true, 1.0, 0.0}}) {
    INFO(k.name);
    ModelParameters m;
    m.alpha = {k.alpha, k.alpha, k.alpha};
    m.gamma = k.gamma;
    m.bath_temperature = 34.175;
    Configuration c;
    if (k.crystal) {
      LatticeOptions o;
      o.N = 2048;
      o.area_fraction = 0.86;
      c = make_s1_crystal(m, o, m.bath_temperature, 17);
    } else {
      c = dense_fluid(m, 2000, 0.8, 17);
    }
    Simulation sim(m, c, 23);
    const Totals t0 = totals(sim.configuration(), m);
    double t = 0;
    while (static_cast<double>(sim.statistics().total_collisions()) < target) {
      t += 1.0;
      sim.run_until(t);
      if (static_cast<std::uint64_t>(t) % 20 == 0) REQUIRE_NOTHROW(sim.check_no_overlaps());
    }
    REQUIRE_NOTHROW(sim.check_no_overlaps());
    CHECK(sim.statistics().guarded_elastic == 0);
    if (k.gamma == 0.0) {
      const Totals t1 = totals(sim.configuration(), m);
      const double n = static_cast<double>(sim.statistics().total_collisions());
      const double drift = 1e-15 * std::sqrt(n) * 10;  // 10 x the random-walk estimate
      CHECK(std::abs(t1.px - t0.px) < drift * t0.momentum_scale);
      CHECK(std::abs(t1.py - t0.py) < drift * t0.momentum_scale);
      CHECK(std::abs(t1.energy - t0.energy) < drift * t0.energy);
    }
  }
}

TEST_CASE("an inelastic collapse ends the run with an error at any N, never a hang", "[sim][errors][collapse]") {
  // alpha = 0.05 without the collapse guard (elastic_threshold 0), the seed's bath: clusters
  // collapse within t ~ 0.1. Before, two ways never ended: at N = 300 a pair at contact with a
  // normal velocity ~1e-17, which the predictor and the collision rule saw on opposite sides of
  // round-off, repeated as a void event at one time (no collision counted); at N = 20 000 a real
  // collapse (2^20 collisions in no time) stayed under the check's floor of 100 N collisions,
  // which a check every 2^20 events can never pass above N = 10 485. (The CLI's
  // `sample --N 300 --phi 0.2 --alpha 0.05 --elastic-threshold 0` ran for ever.)
  ModelParameters m;
  m.alpha = {0.05, 0.05, 0.05};
  m.elastic_threshold = 0.0;
  m.bath_temperature = 25.0;
  m.kick_schedule = GENERATE(KickSchedule::staggered, KickSchedule::synchronous);
  for (const std::size_t N : {std::size_t{300}, std::size_t{20000}}) {
    INFO("N = " << N << ", kick schedule " << to_string(m.kick_schedule));
    Simulation sim(m, dense_fluid(m, N, 0.2, 1), 1);
    CHECK_THROWS_WITH(sim.run_until(1.0), Catch::Contains("Inelastic collapse: raise --elastic-threshold or alpha"));
    CHECK(sim.time() < 1.0);
  }
  // The collapse guard of the default threshold keeps the same system running.
  ModelParameters guarded = m;
  guarded.elastic_threshold = 1e-7;
  Simulation sim(guarded, dense_fluid(guarded, 300, 0.2, 1), 1);
  CHECK_NOTHROW(sim.run_until(1.0));
}
