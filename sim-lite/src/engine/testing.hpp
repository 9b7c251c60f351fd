#pragma once
// Knobs for tests and benchmarks only, kept out of the public headers: they change
// how the engine computes, never what (the same trajectory bit for bit), or they
// make a benchmark's bath unlike a run's. Neither is saved in a state.
#include "granmix/sim/simulation.hpp"

namespace granmix::sim {
namespace engine {
// How a prediction scans its neighbour list (docs/sampler.md §2): the same events bit
// for bit, only speed differs. `automatic` takes the compacting scan without a bath
// and the branching one with it (bench/README.md).
enum class PairScan { automatic, branching, compacting };
}  // namespace engine

namespace testing {
using PairScan = engine::PairScan;

struct EngineAccess {
  // How a prediction scans its neighbour list (engine/engine.hpp): `automatic` (the
  // default), `branching` or `compacting`; the same events bit for bit.
  static void set_pair_scan(Simulation& simulation, engine::PairScan scan);
  // Kick every particle at the same times k dt (a global kick, processed as N
  // simultaneous kick events) instead of at staggered phases; resynchronizes.
  static void set_synchronous_kicks(Simulation& simulation, bool on);
  // Whether a pair scan first prefetches the neighbours' hot records: -1 by the records'
  // size (tuning::kPrefetchRecordsAbove, the default), 0 never, 1 always; same events.
  static void set_neighbour_prefetch(Simulation& simulation, int request);
};
}  // namespace testing
}  // namespace granmix::sim
