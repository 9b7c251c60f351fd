// A fixed amount of simulated time (not of wall time), for instruction counts:
// bench/instructions_per_collision.sh runs it under callgrind for two lengths and
// divides the difference in instructions by the difference in collisions, which
// cancels the identical preparation. Usage: granmix_bench_sampler_fixed N PHI TIME [bath=0|1]
// Prints "collisions C events E" of the production run.
#include <cstdio>
#include <cstdlib>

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
  const bool bath = argc > 4 && std::atoi(argv[4]) != 0;
  const ModelParameters m = bath ? granmix::bench::seed_bath_model() : granmix::bench::elastic_model();
  const Configuration start = granmix::bench::prepare(m, N, phi);
  Simulation sim(m, start, 1);
  sim.run_until(0.05);
  const auto s0 = sim.statistics();
  sim.run_until(0.05 + time);
  const auto& s = sim.statistics();
  const auto collisions = s.total_collisions() - s0.total_collisions();
  const auto events = collisions + (s.stale_events - s0.stale_events) + (s.list_updates - s0.list_updates) +
                      (s.kicks - s0.kicks);
  std::printf("collisions %llu events %llu\n", static_cast<unsigned long long>(collisions),
              static_cast<unsigned long long>(events));
  return 0;
}
