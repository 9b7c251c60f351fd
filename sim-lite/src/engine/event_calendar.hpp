#pragma once
// The event calendar of the EDMD engine (docs/sampler.md §2): one pending event
// per particle, ordered by (time, particle index). After G. Paul, J. Comput.
// Phys. 221, 615 (2007): time is cut into buckets of width `width`; the events of
// the current bucket sit in a small binary heap, later ones in unsorted doubly
// linked per-bucket lists of a circular calendar of `slots` buckets, and events
// beyond the calendar's window in an overflow list re-filed each time the
// calendar wraps. Insertions and removals outside the current bucket are O(1)
// and touch a few words; only the few events of the current bucket are sorted.
//
// The order in which events come out depends only on (time, index), never on
// the bucket width: the width is a speed knob, not part of the trajectory.
// Times must be >= 0 (their bit patterns then order like the numbers).
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/calendar_parts.hpp"
#include "engine/records.hpp"

namespace granmix::sim::detail {

class EventCalendar : private CalendarWindow {
 public:
  // `n` particles, all without an event; `width` > 0; `slots` a power of two.
  void reset(std::size_t n, double start_time, double width, std::size_t slots) {
    link_.assign(n, Link{});
    head_.assign(slots, kNone);
    start_window(start_time, width, slots);
    near_.clear();
    overflow_ = kNone;
    in_buckets_ = 0;
    in_overflow_ = 0;
  }

  // Sets (or replaces) particle i's event time.
  void update(std::int32_t i, double time) {
    Link& l = link_[i];
    // The particle whose event was just taken (the heap's top) staying in the current
    // bucket, the common case: one sift down instead of an erase and a push.
    if (l.where == kNear && l.place == 0 && place_of(time) == kNear) {
      l.time = time;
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
  // The particles an update of i would touch besides i, in two stages for callers with work to do
  // in between (bench/README.md, thirteenth session): i's neighbours in its bucket list (reads
  // link_[i], prefetched earlier), then the bucket a new time goes to and, once that has arrived,
  // its head's link. Hints only: nothing changes.
  void prefetch_unlink(std::int32_t i) const {
    const Link& l = link_[i];
    if (l.where == kBucket || l.where == kOverflow) {
      if (l.prev != kNone) __builtin_prefetch(&link_[l.prev], 1);
      if (l.next != kNone) __builtin_prefetch(&link_[l.next], 1);
    }
  }
  void prefetch_bucket(double time) const {
    if (place_of(time) == kBucket) __builtin_prefetch(&head_[slot_of(time)]);
  }
  void prefetch_bucket_head(double time) const {
    if (place_of(time) != kBucket) return;
    if (const std::int32_t head = head_[slot_of(time)]; head != kNone) __builtin_prefetch(&link_[head], 1);
  }

  std::size_t memory_bytes() const {
    return link_.capacity() * sizeof(Link) + head_.capacity() * sizeof(std::int32_t) +
           near_.memory_bytes();
  }

 private:
  static constexpr std::int32_t kNone = -1;
  struct Link {
    std::int32_t prev = kNone, next = kNone;
    std::int32_t place = 0;  // bucket slot (kBucket) or heap position (kNear)
    std::int32_t where = kAbsent;
    double time = 0.0;
  };

  void insert(std::int32_t i, double time) {
    Link& l = link_[i];
    l.time = time;
    const Where where = place_of(time);
    if (where == kOverflow) {
      l.where = kOverflow;
      push_list(overflow_, i);
      ++in_overflow_;
      return;
    }
    if (where == kNear) {
      near_push(i, time);
    } else {
      l.where = kBucket;
      l.place = slot_of(time);
      push_list(head_[l.place], i);
      ++in_buckets_;
    }
  }

  void remove(std::int32_t i) {
    Link& l = link_[i];
    switch (l.where) {
      case kNear: near_erase(l.place); break;
      case kBucket: unlink(head_[l.place], i); --in_buckets_; break;
      case kOverflow: unlink(overflow_, i); --in_overflow_; break;
      default: break;
    }
    l.where = kAbsent;
  }

  void push_list(std::int32_t& head, std::int32_t i) {
    Link& l = link_[i];
    l.prev = kNone;
    l.next = head;
    if (head != kNone) link_[head].prev = i;
    head = i;
  }
  void unlink(std::int32_t& head, std::int32_t i) {
    const Link& l = link_[i];
    if (l.prev != kNone) link_[l.prev].next = l.next;
    else head = l.next;
    if (l.next != kNone) link_[l.next].prev = l.prev;
  }

  // The current bucket is done: move on to the next non-empty one. False if no
  // finite event is left.
  bool advance() {
    while (near_.empty()) {
      if (in_buckets_ == 0) {
        // Nothing in the window: jump to the earliest overflow event.
        if (in_overflow_ == 0) return false;
        double earliest = std::numeric_limits<double>::infinity();
        for (std::int32_t i = overflow_; i != kNone; i = link_[i].next) earliest = std::fmin(earliest, link_[i].time);
        if (!std::isfinite(earliest)) return false;
        current_ = static_cast<std::int64_t>(std::floor(earliest * inverse_width_)) - 1;
        refile_overflow(current_ + 1);
      }
      ++current_;
      if ((current_ & static_cast<std::int64_t>(mask_)) == 0) refile_overflow(current_);
      std::int32_t& head = head_[current_ & static_cast<std::int64_t>(mask_)];
      for (std::int32_t i = head; i != kNone;) {
        const std::int32_t next = link_[i].next;
        --in_buckets_;
        near_push(i, link_[i].time);
        i = next;
      }
      head = kNone;
    }
    return true;
  }

  // The window now starts at bucket `first`: file the overflow events that fit.
  void refile_overflow(std::int64_t first) {
    const double limit = static_cast<double>(first + static_cast<std::int64_t>(mask_) + 1);
    for (std::int32_t i = overflow_; i != kNone;) {
      const std::int32_t next = link_[i].next;
      if (link_[i].time * inverse_width_ < limit) {
        unlink(overflow_, i);
        --in_overflow_;
        link_[i].where = kAbsent;
        insert(i, link_[i].time);
      }
      i = next;
    }
  }

  // ---- the binary heap of the current bucket (engine/calendar_parts.hpp) ----
  void near_push(std::int32_t i, double time) {
    link_[i].where = kNear;
    near_.push(link_, i, time);
  }
  void near_erase(std::int32_t pos) { near_.erase(link_, pos); }

  engine::AlignedVector<Link> link_;  // huge pages when large (engine/records.hpp)
  engine::AlignedVector<std::int32_t> head_;
  BucketHeap<engine::AlignedVector<Link>> near_;
  std::int32_t overflow_ = kNone;
  std::size_t in_buckets_ = 0, in_overflow_ = 0;
};

}  // namespace granmix::sim::detail
