// Collisions per second of the EDMD engine on one core, vs N and state, elastic
// without bath and with the bath at the seed's parameters; bytes per particle;
// the cost of a bath kick relative to a collision. Prints a Markdown table.
// Usage: granmix_bench_sampler [max_N=100000] [seconds_per_point=2] [min_N=1000] [phi,...]
// Environment: GRANMIX_BENCH_ROWS=ebgk picks rows (elastic, seed bath, global kick,
// kick cost; default all; K: kick cost of synchronous kicks; S: seed bath, synchronous against
// staggered kicks interleaved; p: neighbour prefetch on against off; h: huge pages on against
// off; u: the next events' hot records and lists prefetched against not; c: a collision's calendar links
// prefetched behind both predictions against not; l: the lazy-deletion calendar against the
// doubly linked one; n: the neighbours' hot records prefetched an event ahead against not; v: the vector
// pair test against the scalar scans; r: the cost per collision at N > 10^4 against N = 10^4,
// interleaved in one process), GRANMIX_BENCH_DETAIL=1 adds list statistics,
// GRANMIX_SHELL=d sets the list shell of the elastic row, GRANMIX_PAIR_SCAN=branching | compacting |
// vector its pair scan (profiling aids).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "engine/testing.hpp"
#include "granmix/sim/simulation.hpp"
#include "sampler_states.hpp"

using namespace granmix::sim;
using granmix::bench::prepare;
using clock_type = std::chrono::steady_clock;

namespace {

// Runs for about `seconds` of wall time after a short warm-up.
void timed_run(Simulation& sim, double seconds, double& wall, std::uint64_t& collisions, std::uint64_t& kicks) {
  sim.run_until(sim.time() + 0.05);
  const auto s0 = sim.statistics();
  const auto t0 = clock_type::now();
  double chunk = 0.01;
  do {
    sim.run_until(sim.time() + chunk);
    chunk *= 1.5;
    wall = std::chrono::duration<double>(clock_type::now() - t0).count();
  } while (wall < seconds);
  collisions = sim.statistics().total_collisions() - s0.total_collisions();
  kicks = sim.statistics().kicks - s0.kicks;
}

// Runs a and b in alternating slices of the same simulated time, for about
// `seconds` of wall time in all: this machine drifts between a slow and a fast
// mode over seconds to minutes, and interleaving gives both the same mix of
// modes, so their ratio is robust where two consecutive timed runs are not.
struct Slices {
  double wall = 0;
  std::uint64_t collisions = 0, kicks = 0;
};
// `before_a`, `before_b` run before each of a's and b's slices (untimed). b's slices are
// `b_scale` times a's in simulated time: N_a / N_b gives two sizes slices of equal collisions.
void interleaved_run(Simulation& a, Simulation& b, double seconds, Slices& sa, Slices& sb,
                     const std::function<void()>& before_a = [] {}, const std::function<void()>& before_b = [] {},
                     double b_scale = 1.0, double slice_seconds = 0.01) {
  before_a();
  a.run_until(a.time() + 0.05);
  before_b();
  b.run_until(b.time() + 0.05);
  const auto a0 = a.statistics(), b0 = b.statistics();
  // A slice of ~10 ms (slice_seconds): long enough to keep the caches warm, short against the drift.
  double slice = 0.001;
  before_a();
  const double a_start = a.time();
  for (auto t0 = clock_type::now(); std::chrono::duration<double>(clock_type::now() - t0).count() < slice_seconds;)
    a.run_until(a.time() + slice), slice *= 1.2;
  before_b();
  b.run_until(b.time() + (a.time() - a_start) * b_scale);
  while (sa.wall + sb.wall < seconds) {
    before_a();
    auto t0 = clock_type::now();
    a.run_until(a.time() + slice);
    sa.wall += std::chrono::duration<double>(clock_type::now() - t0).count();
    before_b();
    t0 = clock_type::now();
    b.run_until(b.time() + slice * b_scale);
    sb.wall += std::chrono::duration<double>(clock_type::now() - t0).count();
  }
  sa.collisions = a.statistics().total_collisions() - a0.total_collisions();
  sb.collisions = b.statistics().total_collisions() - b0.total_collisions();
  sa.kicks = a.statistics().kicks - a0.kicks;
  sb.kicks = b.statistics().kicks - b0.kicks;
}

void print_detail(const Simulation& sim) {
  const auto& s = sim.statistics();
  const double n = static_cast<double>(s.total_collisions());
  std::printf("  (list length %.2f, shell %.3f sigma_max; per collision: stale %.3f, list updates %.3f, kicks %.3f)\n",
              sim.mean_list_length(), sim.list_shell(), static_cast<double>(s.stale_events) / n,
              static_cast<double>(s.list_updates) / n, static_cast<double>(s.kicks) / n);
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t max_N = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 100000;
  const double seconds = argc > 2 ? std::atof(argv[2]) : 2.0;
  const std::size_t min_N = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 0;
  const char* rows_env = std::getenv("GRANMIX_BENCH_ROWS");
  const std::string rows = rows_env ? rows_env : "ebgk";
  const auto row = [&rows](char c) { return rows.find(c) != std::string::npos; };
  std::vector<double> phis{0.5, 0.8, 0.86};
  if (argc > 4) {  // a comma-separated subset, for quick checks
    phis.clear();
    for (char* s = argv[4]; *s;) {
      char* end;
      phis.push_back(std::strtod(s, &end));
      s = *end ? end + 1 : end;
    }
  }
  std::printf("| N | phi | state | bath | collisions/s | kicks per collision | bytes/particle |\n|---|---|---|---|---|---|---|\n");
  std::vector<std::string> ab_lines;  // row 'p', printed after the table
  double kick_ratio_sum = 0;
  int kick_ratio_count = 0;
  double sync_ratio_sum = 0;  // row 'K'
  int sync_ratio_count = 0;
  for (std::size_t N : {std::size_t{1000}, std::size_t{2000}, std::size_t{10000}, std::size_t{100000}, std::size_t{1000000}}) {
    if (N > max_N) break;
    if (N < min_N) continue;
    for (double phi : phis) {
      const ModelParameters elastic = granmix::bench::elastic_model();
      const Configuration start = prepare(elastic, N, phi);
      const char* state = phi > 0.84 ? "S1" : "fluid";
      double wall = 0;
      std::uint64_t coll = 1, kicks = 0;
      if (row('e')) {
        Simulation sim(elastic, start, 1);
        if (const char* shell = std::getenv("GRANMIX_SHELL")) sim.set_list_shell(std::atof(shell));
        granmix::bench::apply_pair_scan_from_environment(sim);  // profiling aid; the default here: vector
        timed_run(sim, seconds, wall, coll, kicks);
        std::printf("| %zu | %.2f | %s | none, alpha = 1 | %.3g | 0 | %.0f |\n", N, phi, state, coll / wall,
                      static_cast<double>(sim.memory_bytes()) / N);
        if (std::getenv("GRANMIX_BENCH_DETAIL")) print_detail(sim);
      }
      if (row('b')) {
        const ModelParameters seed_model = granmix::bench::seed_bath_model();
        Simulation sim(seed_model, start, 1);
        timed_run(sim, seconds, wall, coll, kicks);
        std::printf("| %zu | %.2f | %s | seed: alpha 0.94, T_b 34.175, dt 0.01 | %.3g | %.2f | %.0f |\n", N, phi, state,
                    coll / wall, static_cast<double>(kicks) / coll, static_cast<double>(sim.memory_bytes()) / N);
        if (std::getenv("GRANMIX_BENCH_DETAIL")) print_detail(sim);
      }
      if (row('g')) {
        // The same bath with synchronous kicks (every particle at k dt, all re-predicted
        // at once; docs/sampler.md §3): the alternative to staggered per-particle kicks.
        ModelParameters seed_model = granmix::bench::seed_bath_model();
        seed_model.kick_schedule = KickSchedule::synchronous;
        Simulation sim(seed_model, start, 1);
        timed_run(sim, seconds, wall, coll, kicks);
        std::printf("| %zu | %.2f | %s | seed, synchronous kicks | %.3g | %.2f | %.0f |\n", N, phi, state,
                    coll / wall, static_cast<double>(kicks) / coll, static_cast<double>(sim.memory_bytes()) / N);
      }
      if (row('p')) {
        // The neighbour prefetch (tuning::kPrefetchRecordsAbove) on against off, the same
        // elastic trajectory in interleaved slices (interleaved_run): the ratio of rates.
        Simulation on(elastic, start, 1), off(elastic, start, 1);
        granmix::sim::testing::EngineAccess::set_neighbour_prefetch(on, 1);
        granmix::sim::testing::EngineAccess::set_neighbour_prefetch(off, 0);
        Slices a, b;
        interleaved_run(on, off, 2.0 * seconds, a, b);
        char line[200];
        std::snprintf(line, sizeof line, "prefetch on / off, N = %zu, phi = %.2f, elastic: %.3f (%.3g vs %.3g collisions/s)", N,
                      phi, (a.collisions / a.wall) / (b.collisions / b.wall), a.collisions / a.wall, b.collisions / b.wall);
        ab_lines.push_back(line);
      }
      // A speed knob on against off, elastic and with the seed's bath: the same trajectory in
      // interleaved slices, one line per bath with the ratio of rates.
      const auto on_off = [&](const char* what, const std::function<void(Simulation&, Simulation&)>& knob) {
        for (int with_bath = 0; with_bath < 2; ++with_bath) {
          const ModelParameters m = with_bath ? granmix::bench::seed_bath_model() : elastic;
          Simulation on(m, start, 1), off(m, start, 1);
          knob(on, off);
          Slices a, b;
          interleaved_run(on, off, 2.0 * seconds, a, b);
          char line[240];
          std::snprintf(line, sizeof line, "%s / not, N = %zu, phi = %.2f, %s: %.3f (%.3g vs %.3g collisions/s)", what, N, phi,
                        with_bath ? "seed bath" : "elastic", (a.collisions / a.wall) / (b.collisions / b.wall),
                        a.collisions / a.wall, b.collisions / b.wall);
          ab_lines.push_back(line);
        }
      };
      using granmix::sim::testing::EngineAccess;
      // The hot records and lists of the next two events' particles (not only their cold records).
      if (row('u'))
        on_off("upcoming events' hot records and lists prefetched",
               [](Simulation&, Simulation& off) { EngineAccess::set_upcoming_prefetch(off, false); });
      // A collision's calendar links prefetched behind both predictions (tuning::kPrefetchCalendarAbove).
      if (row('c'))
        on_off("calendar links prefetched", [](Simulation& on, Simulation& off) {
          EngineAccess::set_calendar_prefetch(on, 1);
          EngineAccess::set_calendar_prefetch(off, 0);
        });
      // The lazy-deletion calendar (the default) against the doubly linked bucket lists.
      if (row('l'))
        on_off("lazy calendar", [](Simulation& on, Simulation& off) {
          EngineAccess::set_lazy_calendar(on, 1);
          EngineAccess::set_lazy_calendar(off, 0);
        });
      // The neighbours' hot records prefetched an event ahead and the partner's before the first
      // prediction (tuning::kPrefetchNeighboursAheadAbove).
      if (row('n'))
        on_off("neighbours prefetched ahead", [](Simulation& on, Simulation& off) {
          EngineAccess::set_neighbour_prefetch_ahead(on, 1);
          EngineAccess::set_neighbour_prefetch_ahead(off, 0);
        });
      // The vector pair test (engine/vector_pair_scan.hpp, the default with AVX2) against the
      // scalar scan the engine takes without AVX2 (compacting without a bath, branching with it).
      if (row('v'))
        on_off("vector pair test", [](Simulation& on, Simulation& off) {
          using granmix::sim::testing::PairScan;
          EngineAccess::set_pair_scan(on, PairScan::vector);
          EngineAccess::set_pair_scan(off, off.model().gamma > 0.0 ? PairScan::branching : PairScan::compacting);
        });
      if (row('h')) {
        // Transparent huge pages for the engine's large arrays (engine/records.hpp) against
        // 4 KiB pages, the same elastic trajectory in interleaved slices; the flag is set
        // before each slice, so each run's (re)allocations get its own kind of page.
        using granmix::sim::testing::EngineAccess;
        for (int with_bath = 0; with_bath < 2; ++with_bath) {
          const ModelParameters m = with_bath ? granmix::bench::seed_bath_model() : elastic;
          EngineAccess::set_huge_pages(true);
          Simulation huge(m, start, 1);
          const std::size_t huge_bytes = EngineAccess::huge_page_bytes();
          EngineAccess::set_huge_pages(false);
          Simulation small(m, start, 1);
          Slices a, b;
          interleaved_run(huge, small, 2.0 * seconds, a, b, [] { EngineAccess::set_huge_pages(true); },
                          [] { EngineAccess::set_huge_pages(false); });
          EngineAccess::set_huge_pages(true);
          char line[240];
          std::snprintf(line, sizeof line,
                        "huge pages on / off, N = %zu, phi = %.2f, %s: %.3f (%.3g vs %.3g collisions/s; %.0f MiB in huge "
                        "pages after the first run's set-up)",
                        N, phi, with_bath ? "seed bath" : "elastic", (a.collisions / a.wall) / (b.collisions / b.wall),
                        a.collisions / a.wall, b.collisions / b.wall, static_cast<double>(huge_bytes) / (1 << 20));
          ab_lines.push_back(line);
        }
      }
      if (row('r') && N > 10000) {
        // The cost per collision at this N against N = 10^4 (issue 17: within 2x at 10^6), both in
        // one process in interleaved slices of equal collisions (b's slices N_10^4 / N as long),
        // so both see the same mix of the machine's fast and slow phases; slices of ~0.2 s, so that
        // refilling the caches after the other run's slice costs either < 1 %.
        const Configuration small_start = prepare(elastic, 10000, phi);
        for (int with_bath = 0; with_bath < 2; ++with_bath) {
          const ModelParameters m = with_bath ? granmix::bench::seed_bath_model() : elastic;
          Simulation small(m, small_start, 1), large(m, start, 1);
          Slices a, b;
          interleaved_run(small, large, 4.0 * seconds, a, b, [] {}, [] {}, 10000.0 / static_cast<double>(N), 0.2);
          char line[240];
          std::snprintf(line, sizeof line,
                        "per collision, N = %zu against N = 10000 in one process, phi = %.2f, %s: %.2f (%.3g vs %.3g "
                        "collisions/s)",
                        N, phi, with_bath ? "seed bath" : "elastic", (a.collisions / a.wall) / (b.collisions / b.wall),
                        b.collisions / b.wall, a.collisions / a.wall);
          ab_lines.push_back(line);
        }
      }
      if (row('S')) {
        // The seed's bath with synchronous against staggered kicks, interleaved in one
        // process (interleaved_run): the ratio of collision rates, same bath, same start.
        ModelParameters staggered = granmix::bench::seed_bath_model(), synchronous = staggered;
        synchronous.kick_schedule = KickSchedule::synchronous;
        Simulation a(synchronous, start, 1), b(staggered, start, 1);
        Slices sa, sb;
        interleaved_run(a, b, 2.0 * seconds, sa, sb);
        char line[200];
        std::snprintf(line, sizeof line,
                      "seed bath, synchronous / staggered kicks, N = %zu, phi = %.2f: %.3f (%.3g vs %.3g collisions/s)", N,
                      phi, (sa.collisions / sa.wall) / (sb.collisions / sb.wall), sa.collisions / sa.wall,
                      sb.collisions / sb.wall);
        ab_lines.push_back(line);
      }
      // Kick cost (rows k: staggered, K: synchronous kicks, docs/sampler.md §3): a bath so weak it
      // changes nothing, so the trajectory is (all but) the elastic one and the extra wall time is
      // the kicks' own cost; timed in slices interleaved with the elastic run (interleaved_run).
      const auto kick_cost = [&](KickSchedule schedule, double& ratio_sum, int& ratio_count) {
        ModelParameters ghost = elastic;
        ghost.gamma = 1e-12;
        ghost.kick_schedule = schedule;
        Simulation reference(elastic, start, 1), sim(ghost, start, 1);
        // the elastic row's scan (the vector pass, the scalar compacting one without AVX2), so only the kicks differ
        granmix::sim::testing::EngineAccess::set_pair_scan(sim, granmix::sim::testing::PairScan::vector);
        Slices e, g;
        interleaved_run(reference, sim, 2.0 * seconds, e, g);
        const double per_elastic = e.wall / static_cast<double>(e.collisions);
        const std::string name = to_string(schedule);
        char line[200];
        if (g.kicks < 5 * N) {  // a synchronous kick is one big event: a few in the window, or the ratio is noise
          std::snprintf(line, sizeof line,
                        "%s kick cost, N = %zu, phi = %.2f: not measured (%.3g kicks per particle in the window; "
                        "raise the seconds per row)", name.c_str(), N, phi, static_cast<double>(g.kicks) / N);
        } else {
          const double per_kick = (g.wall - static_cast<double>(g.collisions) * per_elastic) / static_cast<double>(g.kicks);
          ratio_sum += per_kick / per_elastic;
          ++ratio_count;
          std::snprintf(line, sizeof line, "%s kick cost, N = %zu, phi = %.2f: %.3f of a collision", name.c_str(), N, phi,
                        per_kick / per_elastic);
        }
        ab_lines.push_back(line);
      };
      if (row('K')) kick_cost(KickSchedule::synchronous, sync_ratio_sum, sync_ratio_count);
      if (row('k')) kick_cost(KickSchedule::staggered, kick_ratio_sum, kick_ratio_count);
    }
  }
  for (const auto& line : ab_lines) std::printf("%s\n", line.c_str());
  std::printf("\nCost of one bath kick relative to one collision (mean over the rows): %.2f\n",
              kick_ratio_count ? kick_ratio_sum / kick_ratio_count : 0.0);
  if (sync_ratio_count)
    std::printf("Cost of one synchronous kick relative to one collision (mean over the rows): %.2f\n",
                sync_ratio_sum / sync_ratio_count);
  return 0;
}
