#pragma once
// What both event calendars (engine/event_calendar.hpp, engine/lazy_event_calendar.hpp;
// docs/sampler.md §2) share: the window of buckets that decides where an event goes, and the
// binary heap of the current bucket.
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace granmix::sim::detail {

// Time cut into buckets of `width`: the current bucket (its events in the heap), the next
// `slots` - 1 buckets of a circular calendar, and an overflow beyond.
class CalendarWindow {
 protected:
  enum Where : std::uint8_t { kAbsent = 0, kNear = 1, kBucket = 2, kOverflow = 3 };

  // `width` > 0; `slots` a power of two.
  void start_window(double start_time, double width, std::size_t slots) {
    mask_ = slots - 1;
    inverse_width_ = 1.0 / width;
    current_ = static_cast<std::int64_t>(std::floor(start_time * inverse_width_));
  }

  // Where an event at `time` goes: the current bucket's heap, a later bucket of the
  // calendar's window, or the overflow beyond it.
  Where place_of(double time) const {
    const double b = time * inverse_width_;
    if (!(b < static_cast<double>(current_ + static_cast<std::int64_t>(mask_) + 1))) return kOverflow;
    return static_cast<std::int64_t>(b) <= current_ ? kNear : kBucket;  // the cast floors: b >= 0
  }

  // The calendar slot of a time in the window (place_of(time) == kBucket).
  std::int32_t slot_of(double time) const {
    return static_cast<std::int32_t>(static_cast<std::int64_t>(time * inverse_width_) & static_cast<std::int64_t>(mask_));
  }

  std::size_t mask_ = 0;
  double inverse_width_ = 1.0;
  std::int64_t current_ = 0;  // the current bucket's number
};

// The binary heap of the current bucket: nodes keyed on (bits of the time, particle index), so
// ties come out by index; each particle's position in the heap is kept in its calendar link's
// `place`, so an event can be replaced in O(log n).

// `Links`: the calendar's link array, indexed by particle, each element with a `place` field.
template <class Links>
class BucketHeap {
 public:
  struct Node {
    std::uint64_t key;  // bits of the time (times >= 0 order like their bit patterns)
    std::int32_t index;
  };

  bool empty() const { return nodes_.empty(); }
  std::size_t size() const { return nodes_.size(); }
  void clear() { nodes_.clear(); }
  const Node& operator[](std::size_t k) const { return nodes_[k]; }
  double top_time() const { return std::bit_cast<double>(nodes_[0].key); }
  std::size_t memory_bytes() const { return nodes_.capacity() * sizeof(Node); }

  void push(Links& link, std::int32_t i, double time) {
    nodes_.push_back({std::bit_cast<std::uint64_t>(time), i});
    sift_up(link, static_cast<std::int32_t>(nodes_.size()) - 1);
  }
  // The top particle's event moves to `time`, still in the current bucket: one sift down.
  void replace_top(Links& link, double time) {
    nodes_[0].key = std::bit_cast<std::uint64_t>(time);
    sift_down(link, 0);
  }
  void erase(Links& link, std::int32_t pos) {
    const Node last = nodes_.back();
    nodes_.pop_back();
    if (pos == static_cast<std::int32_t>(nodes_.size())) return;
    nodes_[pos] = last;
    link[last.index].place = pos;
    if (pos > 0 && earlier(last, nodes_[(pos - 1) >> 1])) sift_up(link, pos);
    else sift_down(link, pos);
  }

 private:
  static bool earlier(const Node& a, const Node& b) {
    return a.key < b.key || (a.key == b.key && a.index < b.index);
  }
  void sift_up(Links& link, std::int32_t pos) {
    const Node e = nodes_[pos];
    while (pos > 0) {
      const std::int32_t parent = (pos - 1) >> 1;
      if (!earlier(e, nodes_[parent])) break;
      nodes_[pos] = nodes_[parent];
      link[nodes_[pos].index].place = pos;
      pos = parent;
    }
    nodes_[pos] = e;
    link[e.index].place = pos;
  }
  void sift_down(Links& link, std::int32_t pos) {
    const auto n = static_cast<std::int32_t>(nodes_.size());
    const Node e = nodes_[pos];
    while (true) {
      const std::int32_t l = 2 * pos + 1;
      if (l >= n) break;
      std::int32_t m = l;
      if (l + 1 < n && earlier(nodes_[l + 1], nodes_[l])) m = l + 1;
      if (!earlier(nodes_[m], e)) break;
      nodes_[pos] = nodes_[m];
      link[nodes_[pos].index].place = pos;
      pos = m;
    }
    nodes_[pos] = e;
    link[e.index].place = pos;
  }

  std::vector<Node> nodes_;
};

}  // namespace granmix::sim::detail
