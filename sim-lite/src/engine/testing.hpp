#pragma once
// Knobs for tests and benchmarks only, kept out of the public headers: they change
// how the engine computes, never what (the same trajectory bit for bit). Neither is saved in a state.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granmix/sim/simulation.hpp"

namespace granmix::sim {
namespace engine {
// How a prediction scans its neighbour list (docs/sampler.md §2): the same events bit
// for bit, only speed differs. `vector` is the compacting scan with its first pass four
// candidates at a time (engine/vector_pair_scan.hpp), the scalar compacting scan where the
// processor lacks AVX2. `automatic` takes `vector` where the processor has AVX2, else the
// compacting scan without a bath and the branching one with it (bench/README.md).
enum class PairScan { automatic, branching, compacting, vector };
}  // namespace engine

namespace testing {
using PairScan = engine::PairScan;

struct EngineAccess {
  // How a prediction scans its neighbour list (engine/engine.hpp): `automatic` (the
  // default), `branching` or `compacting`; the same events bit for bit.
  static void set_pair_scan(Simulation& simulation, engine::PairScan scan);
  // Whether a pair scan first prefetches the neighbours' hot records: -1 by the records'
  // size (tuning::kPrefetchRecordsAbove, the default), 0 never, 1 always; same events.
  static void set_neighbour_prefetch(Simulation& simulation, int request);
  // Whether the engine's large arrays allocated from now on ask for transparent huge pages
  // (engine/records.hpp; default true), process-wide; the same events either way.
  static void set_huge_pages(bool on);
  // Whether each event prefetches the hot records and lists of the next two events'
  // particles (the default, `true`) or only their cold records; the same events.
  static void set_upcoming_prefetch(Simulation& simulation, bool on);
  // Whether a collision predicts both partners before updating the calendar and prefetches
  // the calendar links those updates touch: -1 by the records' size (tuning::kPrefetchCalendarAbove,
  // the default), 0 never, 1 always; the same events. Takes effect at once.
  static void set_calendar_prefetch(Simulation& simulation, int request);
  // Which event calendar orders the events: lazy deletion (engine/lazy_event_calendar.hpp) or
  // doubly linked bucket lists (engine/event_calendar.hpp): -1 by the records' size
  // (tuning::kLazyCalendarAbove, the default), 0 the lists, 1 the lazy one; the same events bit
  // for bit. Takes effect at once (the chosen calendar is built from the pending events).
  static void set_lazy_calendar(Simulation& simulation, int request);
  // Whether the neighbours' hot records are prefetched an event ahead (the next event's particle's,
  // at the end of each event) and, where a collision predicts both partners first
  // (set_calendar_prefetch), the partner's before the first prediction:
  // -1 by the records' size (tuning::kPrefetchNeighboursAheadAbove, the default), 0 never,
  // 1 always; the same events. Takes effect at once.
  static void set_neighbour_prefetch_ahead(Simulation& simulation, int request);
  // The event stamps (engine.hpp, stale): start them at `stamp` (to cross 2^32 soon: the same
  // trajectory), and normalize them every `horizon` events (tuning::kStampHorizon = 2^30 - 1 by default;
  // a small one re-predicts old events, so only round-off may change).
  static void set_event_stamps(Simulation& simulation, std::uint32_t stamp, std::uint32_t horizon);
  // Bytes of this process's memory in transparent huge pages now (Linux; 0 elsewhere).
  static std::size_t huge_page_bytes();
  // Synchronous kicks re-predict every particle in one symmetric pass over the lists
  // (the default, `true`) or one particle at a time with the ordinary prediction (the
  // reference path): the same events up to the rounding of each pair's time.
  static void set_batched_kick_prediction(Simulation& simulation, bool on);
  // Every particle's pending event, by particle id: its time and the partner's id (-1 for
  // a list update or a kick).
  struct PendingEvent {
    double time;
    std::int64_t partner;
  };
  static std::vector<PendingEvent> pending_events(const Simulation& simulation);
};
}  // namespace testing
}  // namespace granmix::sim
