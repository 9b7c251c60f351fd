// Both event calendars (sim-lite/src/engine/event_calendar.hpp, doubly linked buckets, and
// engine/lazy_event_calendar.hpp, lazy deletion) against a reference queue (std::set of
// (time, index)): the same events must come out in the same order for any bucket width and
// calendar size, including events far beyond the calendar's window (overflow), events that
// never happen (inf), ties, and (lazy calendar) many stale entries per bucket.
#include "engine/event_calendar.hpp"
#include "engine/lazy_event_calendar.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

using granmix::sim::detail::EventCalendar;
using granmix::sim::detail::LazyEventCalendar;

namespace {

// Runs `steps` pops; after each pop the popped particle and `touched` random
// others get new times drawn ahead of the current time (as the engine does).
template <class Calendar>
void compare_with_reference(double width, std::size_t slots, std::uint32_t seed, int touched = 2) {
  const int n = 200;
  std::mt19937_64 rng(seed);
  std::exponential_distribution<double> ahead(1.0);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto draw = [&](double now) {
    const double r = u(rng);
    if (r < 0.02) return std::numeric_limits<double>::infinity();  // never
    if (r < 0.05) return now + 1000.0 * ahead(rng);                  // far: overflow
    if (r < 0.10) return std::floor((now + ahead(rng)) * 8.0) / 8.0; // ties likely
    return now + ahead(rng);
  };
  Calendar calendar;
  calendar.reset(n, 0.0, width, slots);
  std::set<std::pair<double, int>> reference;
  std::vector<double> time(n);
  auto set_time = [&](int i, double t) {
    reference.erase({time[i], i});
    time[i] = t;
    reference.insert({t, i});
    calendar.update(i, t);
  };
  for (int i = 0; i < n; ++i) {
    time[i] = draw(0.0);
    reference.insert({time[i], i});
    calendar.update(i, time[i]);
  }
  for (int step = 0; step < 20000; ++step) {
    const double t = calendar.next_time();
    REQUIRE(t == reference.begin()->first);
    if (std::isinf(t)) break;
    const int i = calendar.next_particle();
    REQUIRE(i == reference.begin()->second);
    set_time(i, draw(t));
    for (int k = 0; k < touched; ++k) set_time(pick(rng), draw(t));
  }
}

}  // namespace

TEMPLATE_TEST_CASE("event calendar pops events in (time, index) order like a reference queue", "[sim][calendar]",
                   EventCalendar, LazyEventCalendar) {
  // Widths from "everything in one bucket" to "most buckets empty"; calendars
  // from tiny (most events overflow) to large.
  for (double width : {1e-3, 0.05, 1.0, 100.0})
    for (std::size_t slots : {std::size_t{4}, std::size_t{64}, std::size_t{4096}}) {
      INFO("width " << width << ", slots " << slots);
      compare_with_reference<TestType>(width, slots, 7);
      // Ten replaced events per pop: buckets full of stale entries, chains of several blocks.
      compare_with_reference<TestType>(width, slots, 8, 10);
    }
}

TEMPLATE_TEST_CASE("event calendar with no finite event reports inf", "[sim][calendar]", EventCalendar,
                   LazyEventCalendar) {
  TestType calendar;
  calendar.reset(3, 0.0, 0.1, 8);
  for (int i = 0; i < 3; ++i) calendar.update(i, std::numeric_limits<double>::infinity());
  CHECK(std::isinf(calendar.next_time()));
  calendar.update(1, 5.0);  // a real event after a jump over empty buckets
  CHECK(calendar.next_time() == 5.0);
  CHECK(calendar.next_particle() == 1);
}
