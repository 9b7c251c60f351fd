#pragma once
// The engine's particle records and list entries (docs/sampler.md §2). The hot
// record holds exactly what a pair prediction reads (positions and velocities), so a
// neighbour costs one 32-byte load, half a cache line; everything else sits in a
// one-cache-line cold record.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace granmix::sim::engine {

enum EventType : std::uint8_t { kNoEvent = 0, kCollision = 1, kListUpdate = 2, kKick = 3 };

// The data a pair prediction reads, packed into 32 bytes: half a cache line, so a
// neighbour costs one line (and a neighbour next in memory often none). Positions are
// those at the engine's common origin time (Engine::t_origin), not at a time per
// particle: the position now is x + vx (now - t_origin), and a velocity change at `now`
// moves x so that the position now is kept (docs/sampler.md §2, "Positions at a common origin"). The species
// travels in the list entries; stale events are judged by event stamps in the cold record.
struct Hot {
  double x, y, vx, vy;
};
static_assert(sizeof(Hot) == 32);

// Everything else, one cache line (its cell is that of the list centre, computed).
struct alignas(64) Cold {
  double event_time;
  double kick_phase;  // next bath kick at (kick_index + kick_phase) dt: the phase kept, not redrawn per kick
  double centre_x, centre_y;  // where the neighbour list was built
  std::uint64_t kick_index;
  std::uint32_t id;
  std::int32_t partner;
  std::uint32_t predicted_at;  // the stamp of the event that predicted this one (Engine::stale)
  std::uint32_t changed_at;    // the stamp of the event that last changed the velocity
  std::int32_t slot;  // index within the cell's member array
  std::uint8_t event_type;
  std::uint8_t species;
};
static_assert(sizeof(Cold) == 64);

// Transparent huge pages for the engine's large arrays (records, lists, calendar links):
// past ~10^5 particles they span more 4 KiB pages than the TLB holds, and every event
// touches a few random ones (bench/README.md, twelfth session). Where the kernel offers THP
// ("madvise" or "always" in /sys/kernel/mm/transparent_hugepage/enabled) an array of at
// least kHugePage bytes is aligned to 2 MiB and advised; elsewhere nothing changes. Pure
// memory placement: no trajectory depends on it. The flag (engine/testing.hpp) is read at
// each allocation, process-wide, so a benchmark can compare both in one process.
constexpr std::size_t kHugePage = std::size_t{2} << 20;
inline std::atomic<bool>& huge_pages_wanted() {
  static std::atomic<bool> wanted{true};
  return wanted;
}
inline void advise_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Whole 4 KiB pages inside the block only (the block is 2 MiB aligned); the advice is
  // set either way, because freed memory keeps the advice it had and is handed out again.
  const std::size_t length = bytes & ~std::size_t{4095};
  if (length > 0) madvise(p, length, huge_pages_wanted().load(std::memory_order_relaxed) ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
#else
  (void)p, (void)bytes;
#endif
}

// Cache-line-aligned storage (the neighbour lists: one list, one line); huge pages for
// large blocks (above).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  static constexpr std::size_t alignment(std::size_t bytes) {
    return bytes >= kHugePage ? kHugePage : std::max<std::size_t>(64, alignof(T));
  }
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    void* p = ::operator new(bytes, std::align_val_t{alignment(bytes)});
    if (bytes >= kHugePage) advise_pages(p, bytes);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) { ::operator delete(p, std::align_val_t{alignment(n * sizeof(T))}); }
  friend bool operator==(const CacheLineAllocator&, const CacheLineAllocator&) { return true; }
};
template <class T>
using AlignedVector = std::vector<T, CacheLineAllocator<T>>;

// A member of a cell of list centres, its centre and species inline, so a list
// rebuild scans contiguous memory.
struct CellEntry {
  double x = 0, y = 0;  // list centre
  std::int32_t index = -1;
  std::int32_t species = 0;
};

// A neighbour-list entry: the neighbour's index, its species (bit kImageBits) and
// which periodic image of it (code = (sx + 1) + 3 (sy + 1), shift = (sx Lx, sy Ly));
// the partner's entry for this particle carries the opposite image, 8 - code.
constexpr int kImageBits = 4;
constexpr std::uint32_t kImageMask = (1u << kImageBits) - 1;
constexpr int kEntryShift = kImageBits + 1;
constexpr std::uint32_t kEntryLowMask = (1u << kEntryShift) - 1;
constexpr std::int64_t kMaxParticles = std::int64_t{1} << (32 - kEntryShift);
inline std::uint32_t list_entry(std::int32_t j, int code, int species) {
  return (static_cast<std::uint32_t>(j) << kEntryShift) | (static_cast<std::uint32_t>(species) << kImageBits) |
         static_cast<std::uint32_t>(code);
}
inline std::int32_t entry_particle(std::uint32_t entry) { return static_cast<std::int32_t>(entry >> kEntryShift); }
inline int entry_image(std::uint32_t entry) { return static_cast<int>(entry & kImageMask); }
inline int entry_species(std::uint32_t entry) { return static_cast<int>((entry >> kImageBits) & 1u); }
// The neighbour's hot record: its byte offset is the entry with the low bits cleared, since
// a record is 1 << kEntryShift bytes (one AND instead of a shift and a multiply).
static_assert(sizeof(Hot) == (std::size_t{1} << kEntryShift));
inline const Hot& entry_record(const Hot* records, std::uint32_t entry) {
  return *reinterpret_cast<const Hot*>(reinterpret_cast<const char*>(records) + (entry & ~kEntryLowMask));
}
// The same entry for the neighbour's new index (Engine::renumber).
inline std::uint32_t relabelled_entry(std::uint32_t entry, std::int32_t j) {
  return (static_cast<std::uint32_t>(j) << kEntryShift) | (entry & kEntryLowMask);
}

}  // namespace granmix::sim::engine
