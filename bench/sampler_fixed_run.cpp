// A fixed amount of simulated time (not of wall time), for instruction counts:
// bench/instructions_per_collision.sh runs it under callgrind for two lengths and
// divides the difference in instructions by the difference in collisions, which
// cancels the identical preparation. Usage: granmix_bench_sampler_fixed N PHI TIME [bath=0|1]
// bath = 2: a bath so weak it changes nothing (gamma = 1e-12), whose extra instructions over
// bath = 0 are the kicks' own; GRANMIX_SYNCHRONOUS_KICKS=1 kicks every particle at k dt
// (docs/sampler.md §3); GRANMIX_LAZY_CALENDAR=0 or 1 orders events with the doubly linked or the
// lazy calendar whatever N (engine/testing.hpp); GRANMIX_PAIR_SCAN names the pair scan (sampler_states.hpp). Prints "collisions C events E kicks K" of the production run.
#include <cstdio>
#include <cstdlib>

#include "engine/testing.hpp"
#include "granmix/sim/simulation.hpp"
#include "sampler_states.hpp"

using namespace granmix::sim;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s N PHI TIME [bath=0|1]\n", argv[0]);
    return 2;
  }
  const std::size_t N = std::strtoull(argv[1], nullptr, 10);
  const double phi = std::atof(argv[2]), time = std::atof(argv[3]);
  const int bath = argc > 4 ? std::atoi(argv[4]) : 0;
  ModelParameters m = bath == 1 ? granmix::bench::seed_bath_model() : granmix::bench::elastic_model();
  if (bath == 2) m.gamma = 1e-12;
  const Configuration start = granmix::bench::prepare(m, N, phi);
  if (const char* sync = std::getenv("GRANMIX_SYNCHRONOUS_KICKS"); sync && std::atoi(sync) != 0)
    m.kick_schedule = KickSchedule::synchronous;
  Simulation sim(m, start, 1);
  if (bath == 2)  // the elastic run's scan (engine/testing.hpp, PairScan), so only the kicks differ
    granmix::sim::testing::EngineAccess::set_pair_scan(sim, granmix::sim::testing::PairScan::vector);
  granmix::bench::apply_pair_scan_from_environment(sim);
  if (const char* lazy = std::getenv("GRANMIX_LAZY_CALENDAR"); lazy && *lazy)
    granmix::sim::testing::EngineAccess::set_lazy_calendar(sim, std::atoi(lazy) != 0 ? 1 : 0);
  sim.run_until(0.05);
  const auto s0 = sim.statistics();
  sim.run_until(0.05 + time);
  const auto& s = sim.statistics();
  const auto collisions = s.total_collisions() - s0.total_collisions();
  const auto events = collisions + (s.stale_events - s0.stale_events) + (s.list_updates - s0.list_updates) +
                      (s.kicks - s0.kicks);
  std::printf("collisions %llu events %llu kicks %llu\n", static_cast<unsigned long long>(collisions),
              static_cast<unsigned long long>(events), static_cast<unsigned long long>(s.kicks - s0.kicks));
  return 0;
}
