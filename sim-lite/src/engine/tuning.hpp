#pragma once
// Every number of the engine that changes its speed and never its trajectory, in
// one place, each with the measurement that chose it (bench/README.md, "Sampler").
// The list shell is the exception that proves the rule: it changes which pairs a
// list holds, never which collisions happen (docs/sampler.md §2).
#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace granmix::sim::engine::tuning {

// Half the neighbour-list shell d, in units of the largest contact distance, by
// area fraction: dense states want a thin shell (few candidates), dilute ones a
// thick one (few rebuilds). bench/README.md "List shell": at phi = 0.8 d = 0.2-0.25
// is best (0.15 is 5-10% slower), at 0.5 d = 0.5, at 0.2 d >= 0.5. d = 0.2 keeps
// dense lists within one cache line (15 entries).
inline double default_list_shell(double area_fraction) {
  if (area_fraction >= 0.75) return 0.2;
  return std::clamp(0.3 + 2.0 * (0.6 - area_fraction), 0.3, 0.6);
}
// A small box gets a thinner shell so 3 x 3 cells fit, but never below this (in
// units of the largest contact distance): thinner shells rebuild lists every step.
constexpr double kMinListShell = 0.02;

// Words per neighbour list at the start (its length, then up to 15 entries: one
// cache line); doubled for every list when one fills (rare, O(N)).
constexpr std::size_t kInitialListStride = 16;
// Members per cell at the start (cells hold list centres, ~1-3 each); doubled when one fills.
constexpr int kInitialCellCapacity = 8;

// Events per calendar bucket (G. Paul's calendar): bench/README.md, "3 instead of 8
// events per bucket" tried and slower.
constexpr double kEventsPerBucket = 8.0;
// Calendar buckets: a power of two, at least kMinCalendarSlots and at least N / kParticlesPerSlot.
constexpr std::size_t kMinCalendarSlots = 64;
constexpr std::size_t kParticlesPerSlot = 2;

// The lazy-deletion calendar (engine/lazy_event_calendar.hpp) replaces the doubly linked one when
// the hot and cold records outgrow this (N > ~87 000). In one process (GRANMIX_BENCH_ROWS=l,
// bench/README.md, fourteenth session), phi = 0.8, lazy / linked: N = 10^6 1.15 elastic, 1.16
// with the seed's bath; 10^5 1.04 / 1.06-1.09; 10^4 0.94-0.97 (the crossover lies between).
constexpr std::size_t kLazyCalendarAbove = std::size_t{8} << 20;
// Its buckets hold ~32 events and there is a bucket per 8 particles: a bucket's header array
// stays small (1 MiB at N = 10^6) and its last block is written often enough to stay cached.
// N = 10^6, phi = 0.8, lazy / linked (8 per bucket, N / 2 buckets): 8 and N / 2: 1.07 / 1.03;
// 16, N / 4: 1.13 / 1.10; 32, N / 8: 1.16 / 1.16; 64, N / 16: 1.15 / 1.19; 128, N / 32: 1.12 / 1.16.
// The linked calendar at 32 and N / 8 is no faster there (lazy / linked 1.15 / 1.16).
constexpr double kLazyEventsPerBucket = 32.0;
constexpr std::size_t kLazyParticlesPerSlot = 8;

// The neighbours' hot records are prefetched before a pair scan only when all hot
// records outgrow this (the L2 cache, 1 MiB per core here): +2-5% at N <= 5000 without
// the prefetch loop, -10% at N = 1e5 without it (fourth session); tenth session, in one
// process (GRANMIX_BENCH_ROWS=p): on / off = 0.975-0.996 at N = 1e4 (480 KiB of 48-byte records:
// was on below 1 MiB), 1.035 at 1e5 (bench/README.md).
constexpr std::size_t kPrefetchRecordsAbove = std::size_t{1} << 20;
// How many of the calendar's next events have their records prefetched at each pop
// (bench/README.md: "prefetching at event pop", cold records: x1.2 at 1e4, x1.5 at 1e5; their
// hot records and lists too, twelfth session, in one process: x1.08-1.13 at 1e5, x1.00-1.01 at
// 1e4; four events instead of two: no further gain; the partners' records too: 0.92-0.98).
constexpr std::size_t kUpcomingPrefetch = 2;

// A collision predicts both partners before it updates the calendar, prefetching the calendar
// links those updates touch (the partner's bucket neighbours, the new buckets' heads), only when
// the records outgrow this (the last-level cache, 32 MiB here): at N = 10^6, where the calendar's
// random links hold ~30-45 % of the time, on / off = 1.047 and 1.028 elastic, 1.010 and 1.053 with
// the bath (two runs, in one process each); at 10^5 1.00, at 10^4 0.975-0.989 (bench/README.md,
// thirteenth session).
constexpr std::size_t kPrefetchCalendarAbove = std::size_t{32} << 20;

// Past the last-level cache (records > 32 MiB, N > ~350 000), the hot records of the next event's
// particle's neighbours are prefetched at the end of each event (its list was asked for at the
// event's start), and in a collision the partner's neighbours' before the first prediction. In one
// process (GRANMIX_BENCH_ROWS=n, bench/README.md, fourteenth session), on / off, N = 10^6:
// phi = 0.8 1.049 elastic, 1.056 with the seed's bath; 0.86 (S1) 1.091 / 1.096; at 10^5 1.04 / 1.03
// (within the noise: left off there). The next three events' neighbours instead: 0.97-0.98.
constexpr std::size_t kPrefetchNeighboursAheadAbove = std::size_t{32} << 20;

// Event stamps are normalized every this many events, and none is left older (Engine::
// normalize_stamps): just under 2^30, so two stamps compared are always less than 2^31 apart
// (a prediction at most one horizon old at a normalization, a change up to one horizon later).
constexpr std::uint32_t kStampHorizon = (std::uint32_t{1} << 30) - 1;

// Particles are relabelled in cell order every this many events per particle, so
// neighbours stay near in memory (bench/README.md: "cell-sorting the particles").
constexpr std::uint64_t kRenumberEventsPerParticle = 64;

// The runaway check (docs/sampler.md §4) and the stop flag are looked at every 2^20
// events: often enough to stop within milliseconds, rarely enough to cost nothing.
constexpr std::uint64_t kCheckEvents = std::uint64_t{1} << 20;

}  // namespace granmix::sim::engine::tuning
