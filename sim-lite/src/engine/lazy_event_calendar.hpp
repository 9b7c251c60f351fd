#pragma once
// The event calendar of the EDMD engine with lazy deletion (docs/sampler.md §2): the
// same order of events as engine/event_calendar.hpp — (time, particle index), the
// current bucket in a binary heap, later buckets of a circular window, an overflow
// beyond it — but a later bucket is an unsorted bag of (time, particle, stamp)
// entries in blocks of a few cache lines, and replacing a particle's event only
// appends its new entry: the old one stays where it is, marked stale because the
// particle's stamp moved on, and is dropped when its bucket becomes current.
//
// Why (bench/README.md, fourteenth session): at N = 10^6 the doubly linked bucket
// lists cost a collision ~6 random cache lines (the unlinked particle's two list
// neighbours, two bucket heads and their first links) and a dependent load per
// event when a bucket is emptied; here an update touches a bucket's header and its
// last block (2 lines), and emptying a bucket reads contiguous blocks.
//
// The order in which events come out depends only on (time, index): the bucket
// width and the storage are speed knobs, not part of the trajectory. Times must be
// >= 0 (their bit patterns then order like the numbers).
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/calendar_parts.hpp"
#include "engine/records.hpp"

namespace granmix::sim::detail {

class LazyEventCalendar : private CalendarWindow {
 public:
  // `n` particles, all without an event; `width` > 0; `slots` a power of two.
  void reset(std::size_t n, double start_time, double width, std::size_t slots) {
    link_.assign(n, Link{});
    slot_.assign(slots, Slot{});
    blocks_.clear();  // keeps the capacity: a rebuild allocates nothing
    free_ = kNoBlock;
    start_window(start_time, width, slots);
    near_.clear();
    overflow_.clear();
    in_buckets_ = 0;
    in_overflow_ = 0;
  }

  // Sets (or replaces) particle i's event time.
  void update(std::int32_t i, double time) {
    Link& l = link_[i];
    // The particle whose event was just taken (the heap's top) staying in the current
    // bucket, the common case: one sift down instead of an erase and a push.
    if (l.where == kNear && l.place == 0 && place_of(time) == kNear) {
      near_.replace_top(link_, time);
      return;
    }
    remove(i);
    insert(i, time);
  }

  // The earliest event (inf if there is none) and its particle.
  double next_time() {
    if (near_.empty() && !advance()) return std::numeric_limits<double>::infinity();
    return near_.top_time();
  }
  std::int32_t next_particle() const { return near_[0].index; }
  // The particle at position k of the current bucket's heap, or -1: positions 1
  // and 2 hold the likely next events, worth prefetching.
  std::int32_t upcoming_particle(std::size_t k) const { return k < near_.size() ? near_[k].index : kNone; }

  // Starts loading what update(i, ...) will touch first.
  void prefetch(std::int32_t i) const { __builtin_prefetch(&link_[i], 1); }
  // Replacing an event unlinks nothing here: kept for the engine's interface (event_calendar.hpp).
  void prefetch_unlink(std::int32_t) const {}
  // The header of the bucket a new time goes to and, once that has arrived, the block its
  // entry will be written to. Hints only: nothing changes.
  void prefetch_bucket(double time) const {
    if (place_of(time) == kBucket) __builtin_prefetch(&slot_[slot_of(time)]);
  }
  void prefetch_bucket_head(double time) const {
    if (place_of(time) != kBucket) return;
    const Slot& s = slot_[slot_of(time)];
    if (s.block != kNoBlock && s.count < kBlockEntries) __builtin_prefetch(&blocks_[s.block].entry[s.count], 1);
  }

  // Whether emptying a bucket starts loading what the next ones will need (look_ahead): worth
  // it only past the last-level cache (tuning::kPrefetchCalendarAbove). Hints only.
  void set_look_ahead(bool on) { look_ahead_ = on; }

  std::size_t memory_bytes() const {
    return link_.capacity() * sizeof(Link) + slot_.capacity() * sizeof(Slot) + blocks_.capacity() * sizeof(Block) +
           near_.memory_bytes() + overflow_.capacity() * sizeof(Entry);
  }

 private:
  static constexpr std::int32_t kNone = -1;
  static constexpr std::uint32_t kNoBlock = 0xffffffffu;
  struct Link {
    std::int32_t place = 0;   // heap position (kNear)
    std::uint32_t stamp = 0;  // moved on when the particle leaves a bucket or the overflow: older entries are stale
    Where where = kAbsent;
  };
  struct Entry {
    std::uint64_t key;
    std::int32_t index;
    std::uint32_t stamp;
  };
  // The next block of the bucket's chain and seven entries in two cache lines; `next` first,
  // in the line the first entry is written to.
  static constexpr std::uint32_t kBlockEntries = 7;
  struct alignas(128) Block {
    std::uint32_t next;
    Entry entry[kBlockEntries];
  };
  // A bucket: its newest block (entries are appended there; older blocks follow by `next`)
  // and how many entries that block holds.
  struct Slot {
    std::uint32_t block = kNoBlock;
    std::uint32_t count = 0;
  };
  bool current_entry(const Entry& e) const { return link_[e.index].stamp == e.stamp; }

  void insert(std::int32_t i, double time) {
    Link& l = link_[i];
    const Where where = place_of(time);
    if (where == kNear) {
      near_push(i, time);
      return;
    }
    const Entry e{std::bit_cast<std::uint64_t>(time), i, l.stamp};
    l.where = where;
    if (where == kOverflow) {
      overflow_.push_back(e);
      ++in_overflow_;
    } else {
      append(slot_[slot_of(time)], e);
      ++in_buckets_;
    }
  }

  // Leaves a bucket's or the overflow's entry behind as stale: the stamp moves on. A particle
  // has at most one entry with its current stamp, the current one while it is in a bucket or
  // the overflow (an entry taken into the heap leaves with its bucket's blocks).
  void remove(std::int32_t i) {
    Link& l = link_[i];
    switch (l.where) {
      case kNear: near_erase(l.place); break;
      case kBucket: --in_buckets_; ++l.stamp; break;
      case kOverflow: --in_overflow_; ++l.stamp; break;
      default: break;
    }
    l.where = kAbsent;
  }

  void append(Slot& s, const Entry& e) {
    if (s.block == kNoBlock || s.count == kBlockEntries) {
      std::uint32_t b = free_;
      if (b != kNoBlock) {
        free_ = blocks_[b].next;
      } else {
        b = static_cast<std::uint32_t>(blocks_.size());
        blocks_.emplace_back();
      }
      blocks_[b].next = s.block;
      s.block = b;
      s.count = 0;
    }
    blocks_[s.block].entry[s.count++] = e;
  }

  // The current bucket is done: move on to the next non-empty one. False if no
  // finite event is left.
  bool advance() {
    while (near_.empty()) {
      if (in_buckets_ == 0) {
        // Nothing in the window: jump to the earliest overflow event.
        if (in_overflow_ == 0) return false;
        double earliest = std::numeric_limits<double>::infinity();
        for (const Entry& e : overflow_)
          if (current_entry(e)) earliest = std::fmin(earliest, std::bit_cast<double>(e.key));
        if (!std::isfinite(earliest)) return false;
        current_ = static_cast<std::int64_t>(std::floor(earliest * inverse_width_)) - 1;
        refile_overflow(current_ + 1);
      }
      ++current_;
      if ((current_ & static_cast<std::int64_t>(mask_)) == 0) refile_overflow(current_);
      Slot& s = slot_[current_ & static_cast<std::int64_t>(mask_)];
      // The bucket's current entries, newest block first, gathered without a branch on whether
      // each is current (a coin flip that would wait for each particle's link in turn: the
      // links load in parallel), each block returned to the free list once read. An empty
      // bucket can hold stale entries only (in_buckets_ counts current ones).
      std::size_t taken = 0;
      std::uint32_t count = s.count;
      for (std::uint32_t b = s.block; b != kNoBlock;) {
        if (taken + kBlockEntries > taking_.size()) taking_.resize(2 * (taken + kBlockEntries));
        Block& block = blocks_[b];
        for (std::uint32_t k = 0; k < count; ++k) {
          const Entry& e = block.entry[k];
          taking_[taken] = e;
          taken += current_entry(e);
        }
        const std::uint32_t next = block.next;
        block.next = free_;
        free_ = b;
        b = next;
        count = kBlockEntries;
      }
      in_buckets_ -= taken;
      for (std::size_t k = 0; k < taken; ++k) near_push(taking_[k].index, std::bit_cast<double>(taking_[k].key));
      if (look_ahead_) look_ahead();
      s = Slot{};
    }
    return true;
  }

  // Three buckets ahead of the current one, in stages a bucket apart, so each load has arrived
  // when the next stage reads it: the header of the third, the newest block of the second, and
  // the links of the next one's newest entries, which its emptying will check.
  void look_ahead() const {
    const auto m = static_cast<std::int64_t>(mask_);
    __builtin_prefetch(&slot_[(current_ + 3) & m]);
    if (const Slot& s = slot_[(current_ + 2) & m]; s.block != kNoBlock) {
      const char* block = reinterpret_cast<const char*>(&blocks_[s.block]);
      __builtin_prefetch(block);
      __builtin_prefetch(block + 64);
    }
    if (const Slot& s = slot_[(current_ + 1) & m]; s.block != kNoBlock) {
      const Block& block = blocks_[s.block];
      for (std::uint32_t k = 0; k < s.count; ++k) __builtin_prefetch(&link_[block.entry[k].index]);
    }
  }

  // The window now starts at bucket `first`: file the overflow's current entries that fit,
  // keep the others, drop the stale ones.
  void refile_overflow(std::int64_t first) {
    const double limit = static_cast<double>(first + static_cast<std::int64_t>(mask_) + 1);
    refiling_.swap(overflow_);
    overflow_.clear();
    for (const Entry& e : refiling_) {
      if (!current_entry(e)) continue;
      const double time = std::bit_cast<double>(e.key);
      if (time * inverse_width_ < limit) {
        --in_overflow_;
        link_[e.index].where = kAbsent;
        insert(e.index, time);
      } else {
        overflow_.push_back(e);
      }
    }
    refiling_.clear();
  }

  // ---- the binary heap of the current bucket (engine/calendar_parts.hpp) ----
  void near_push(std::int32_t i, double time) {
    link_[i].where = kNear;
    near_.push(link_, i, time);
  }
  void near_erase(std::int32_t pos) { near_.erase(link_, pos); }

  engine::AlignedVector<Link> link_;  // huge pages when large (engine/records.hpp)
  engine::AlignedVector<Slot> slot_;
  engine::AlignedVector<Block> blocks_;
  std::uint32_t free_ = kNoBlock;  // the free blocks, chained by `next`
  BucketHeap<engine::AlignedVector<Link>> near_;
  std::vector<Entry> overflow_, refiling_;
  std::vector<Entry> taking_;  // scratch of advance: the current entries of the bucket being emptied
  std::size_t in_buckets_ = 0, in_overflow_ = 0;
  bool look_ahead_ = false;
};

}  // namespace granmix::sim::detail
