#pragma once
// The EDMD engine (docs/sampler.md §2-4): one predicted event per particle
// (collision, neighbour-list update or bath kick) kept in an event calendar,
// lazy invalidation through event stamps (Engine::stamp), symmetric
// neighbour lists with a shell (cells are used only to rebuild a list), positions
// kept at a common origin time (Engine::t_origin, moved on at every renumbering). Internal: the public face is
// granmix/sim/simulation.hpp; tests and benchmarks reach the knobs through
// engine/testing.hpp.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "engine/event_calendar.hpp"
#include "engine/lazy_event_calendar.hpp"
#include "engine/neighbour_lists.hpp"
#include "engine/pair_kernel.hpp"
#include "engine/records.hpp"
#include "engine/testing.hpp"
#include "engine/tuning.hpp"
#include "engine/vector_pair_scan.hpp"
#include "granmix/sim/simulation.hpp"
#include "random.hpp"

namespace granmix::sim {

namespace engine {
constexpr double kInf = std::numeric_limits<double>::infinity();

inline double wrap(double x, double L) {
  while (x >= L) x -= L;
  while (x < 0.0) x += L;
  if (x >= L) x = 0.0;  // -tiny + L rounded up to L
  return x;
}
}  // namespace engine

struct Simulation::Engine {
  using Hot = engine::Hot;
  using Cold = engine::Cold;

  ModelParameters model;
  std::uint64_t seed = 0;
  double Lx = 0, Ly = 0;
  double now = 0;
  // diameter scale s(t) = scale_ref + rate (t - t_ref)
  double scale_ref = 1.0, rate = 0.0, t_ref = 0.0;
  engine::AlignedVector<Hot> H;  // huge pages when large (engine/records.hpp)
  engine::AlignedVector<Cold> C;
  // Event stamps (docs/sampler.md §2, "Stale events"): every event gets the next stamp; a
  // prediction records the stamp of its event (Cold::predicted_at), a velocity change that of
  // its own (Cold::changed_at). An event with partner j is stale when j's velocity changed in a
  // later event. 32 bits, compared modulo 2^32: normalize_stamps() keeps every stamp within
  // 2^30 events of the current one, so differences never reach 2^31.
  std::uint32_t stamp = 0;
  std::uint32_t events_since_normalized = 0;
  std::uint32_t stamp_horizon = engine::tuning::kStampHorizon;  // engine/testing.hpp
  // The time the hot records' positions refer to: particle i is at H[i].x + H[i].vx (t - t_origin)
  // at time t. Moved to `now` by rebuild() and renumber() (rebase()), so (now - t_origin) stays
  // a few mean free times and the positions keep their precision.
  double t_origin = 0.0;
  // The event calendar: doubly linked bucket lists, or lazy deletion past the last-level cache
  // (tuning::kLazyCalendarAbove); the same events bit for bit, only speed differs.
  detail::LazyEventCalendar lazy_calendar;
  detail::EventCalendar list_calendar;
  bool lazy_calendar_on = false;
  int lazy_calendar_request = -1;  // engine/testing.hpp: -1 by size (tuning.hpp), 0 never, 1 always
  engine::NeighbourLists lists;
  double shell = 0.0;  // d: the displacement that triggers a list update
  double shell_request = 0.0;  // d / sigma_max asked for by set_list_shell, 0: default
  bool prefetch_neighbours = true;  // see prefetched_list
  int prefetch_request = -1;        // engine/testing.hpp: -1 by size (tuning.hpp), 0 never, 1 always
  engine::PairScan pair_scan = engine::PairScan::automatic;  // engine/testing.hpp
  // The compacting scan's first pass four candidates at a time (engine/vector_pair_scan.hpp).
  // `automatic` takes it without a bath where the processor has AVX2: a sixth fewer instructions
  // than the scalar pass, as fast; with a bath the branching scan stays faster at N = 10^5
  // (bench/README.md, sixteenth session). Set by choose_pair_scan() (from pair_scan, the bath
  // and the processor) at construction and whenever the scan is forced.
  bool vector_scan = false;
  void choose_pair_scan() {
    vector_scan = (pair_scan == engine::PairScan::vector ||
                   (pair_scan == engine::PairScan::automatic && model.gamma <= 0.0)) &&
                  engine::vector_scan_available();
  }
  bool prefetch_upcoming_records = true;  // engine/testing.hpp: false, only their cold records
  bool prefetch_calendar = false;  // see run_until's collision
  bool prefetch_neighbours_ahead = false;  // see run_events: an event ahead, and the partner's
  int neighbours_ahead_request = -1;  // engine/testing.hpp: -1 by size (tuning.hpp), 0 never, 1 always
  int calendar_prefetch_request = -1;  // engine/testing.hpp: -1 by size (tuning.hpp), 0 never, 1 always
  bool batched_kick_prediction = true;  // engine/testing.hpp: false, global_kick predicts one by one (the reference)
  // Scratch of scan_pairs_compacting, room for one full list (size_scratch), one array
  // per field: measured 5% fewer instructions per prediction than an array of FixedPair.
  mutable std::vector<double> hit_c, hit_b, hit_disc;
  mutable std::vector<std::uint32_t> hit_entry;  // the hits' list entries (engine::entry_particle)
  // pair constants, indexed [a][b]
  double sigma[2][2]{}, alpha[2][2]{}, reduced_mass[2][2]{}, inv_mass[2]{};
  double decay = 1.0, kick_sd[2]{}, guard_velocity = 0.0;
  double delta_impulse[2][2]{};  // 2 m_ab Delta: the Delta model's extra normal impulse (docs/kinetic-theory.md Eq. 40)
  CollisionStatistics stats;
  // Kinetic energy per species now, kept by the events and recomputed exactly (in id order, so
  // independent of the particle order) at every rebuild; stats.kinetic_time_integral holds
  // int K dt up to kinetic_time.
  double kinetic[2]{};
  double kinetic_time = 0.0;
  const std::atomic<bool>* interrupt = nullptr;  // see Simulation::set_interrupt_flag
  bool interrupted = false;
  double rate_limit = 2e5;  // collisions per particle per sigma_L / thermal_speed() (docs/sampler.md §4)
  std::uint64_t events_since_check = 0, collisions_at_check = 0, kicks_at_check = 0;
  double time_at_check = 0.0;
  // Renumbering particles in cell order keeps neighbours close in memory. It is a
  // relabelling (events, partners, lists and the event queue are remapped, nothing is
  // re-predicted) that also moves the positions' origin to now (rebase), done every
  // tuning::kRenumberEventsPerParticle N events:
  // deterministic, and saved with the state so a resumed run renumbers at the same events.
  std::uint64_t events_since_renumber = 0;

  std::size_t size() const { return H.size(); }
  bool synchronous_kicks() const { return model.kick_schedule == KickSchedule::synchronous; }
  std::uint64_t renumber_every() const { return engine::tuning::kRenumberEventsPerParticle * H.size(); }

  // ---- setup ----
  void set_constants() {
    for (int a = 0; a < 2; ++a) {
      inv_mass[a] = 1.0 / model.mass(a);
      for (int b = 0; b < 2; ++b) {
        sigma[a][b] = model.contact_distance(a, b);
        const double ma = model.mass(a), mb = model.mass(b);
        reduced_mass[a][b] = ma * mb / (ma + mb);
        alpha[a][b] = model.restitution(a, b);
        delta_impulse[a][b] = 2.0 * reduced_mass[a][b] * model.delta;
      }
    }
    if (model.gamma > 0.0) {
      decay = std::exp(-model.gamma * model.bath_interval);
      for (int a = 0; a < 2; ++a)
        kick_sd[a] = std::sqrt(model.bath_temperature / model.mass(a) * -std::expm1(-2.0 * model.gamma * model.bath_interval));
    }
    guard_velocity = model.elastic_threshold * std::sqrt(model.bath_temperature);
    choose_pair_scan();  // it depends on the bath
  }

  void set_cells() {
    // From the species counts, not a sum over particles: independent of their order
    // (a restored state, saved in cell order, must choose the same shell).
    std::size_t n_large = 0;
    for (const Cold& c : C) n_large += c.species;
    const double occupied = 0.25 * M_PI *
                            (static_cast<double>(size() - n_large) * sigma[0][0] * sigma[0][0] +
                             static_cast<double>(n_large) * sigma[1][1] * sigma[1][1]);
    const double sigma_max = model.max_contact_distance();
    const double wanted =
        (shell_request > 0.0 ? shell_request : engine::tuning::default_list_shell(occupied / (Lx * Ly))) * sigma_max;
    // A small box may not fit 3 x 3 cells of sigma_max + 2 d: thin the shell to fit.
    shell = std::min(wanted, 0.5 * (std::min(Lx, Ly) / 3.0 / 1.0001 - sigma_max) * (1.0 - 1e-9));
    if (shell < engine::tuning::kMinListShell * sigma_max)
      shell = std::min(wanted, engine::tuning::kMinListShell * sigma_max);
    if (!lists.configure(Lx, Ly, sigma, shell)) {
      std::ostringstream m;
      m << "box " << Lx << " x " << Ly << " is too small for cell lists (needs at least 3 x 3 cells of "
        << lists.cell_width() << "); use more particles";
      throw ParameterError("N", static_cast<double>(size()), "(larger: " + m.str() + ")");
    }
  }

  double phase(std::uint32_t id) const {
    if (synchronous_kicks()) return 0.0;  // every particle at k dt (docs/sampler.md §3)
    return 1.0 - detail::uniform01(detail::philox(seed, detail::Stream::bath_phase, id, 0).v[0]);  // [0, 1)
  }
  double kick_time_of(const Cold& c) const {
    return model.gamma > 0.0 ? (static_cast<double>(c.kick_index) + c.kick_phase) * model.bath_interval
                             : engine::kInf;
  }
  // Sets c's kick phase (from its id) and its first kick after now.
  void first_kick_index(Cold& c) const {
    c.kick_phase = phase(c.id);
    if (model.gamma <= 0.0) return;
    const double ph = c.kick_phase;
    double k = std::floor(now / model.bath_interval - ph) + 1.0;
    if (k < 0) k = 0;
    c.kick_index = static_cast<std::uint64_t>(k);
    while ((static_cast<double>(c.kick_index) + ph) * model.bath_interval <= now) ++c.kick_index;
  }

  double scale_at(double t) const { return scale_ref + rate * (t - t_ref); }

  // ---- event queue (engine/event_calendar.hpp, engine/lazy_event_calendar.hpp) ----
  template <class Calendar>
  void queue_update(Calendar& calendar, std::int32_t i) { calendar.update(i, C[i].event_time); }

  // ---- stale events ----
  // Within one event every velocity change comes before every prediction, and both carry the
  // event's stamp: an event with partner j is stale exactly when j changed in a later event.
  // This reads only j's cold record, which the collision needs anyway, and a prediction reads
  // nothing of its partner (a counter compared at both ends would cost a random line each).
  bool stale(const Cold& c, const Cold& partner) const {
    return static_cast<std::int32_t>(partner.changed_at - c.predicted_at) > 0;
  }
  void velocity_changed(std::int32_t i) { C[i].changed_at = stamp; }
  // Every stamp within stamp_horizon (2^30 - 1) events of the current one, once every
  // stamp_horizon events: a prediction older than that is made anew (the same event, up to the
  // round-off of its time: in practice never, since it takes ~1000 events per particle at N =
  // 10^6 for a disk to go that long unchanged), an older change is moved up to the horizon
  // (still before every prediction). Then all stamps lie within 2^31 of each other.
  template <class Calendar>
  void normalize_stamps(Calendar& calendar) {
    const std::uint32_t oldest = stamp - stamp_horizon;
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(size()); ++i) {
      Cold& c = C[i];
      if (stamp - c.changed_at > stamp_horizon) c.changed_at = oldest;
      if (stamp - c.predicted_at > stamp_horizon) {
        predict(i);
        queue_update(calendar, i);
      }
    }
    events_since_normalized = 0;
  }
  // Builds the active calendar: buckets sized for ~kEventsPerBucket events each
  // (kLazyEventsPerBucket for the lazy one), from the mean time to the particles'
  // next events; the calendar spans a few such times. Only speed depends on this choice.
  void queue_build() {
    double ahead = 0.0;
    std::size_t finite = 0;
    for (const Cold& c : C)
      if (std::isfinite(c.event_time)) ahead += c.event_time - now, ++finite;
    // Per calendar (tuning.hpp): the lazy one wants fewer, fuller buckets.
    const double per_bucket =
        lazy_calendar_on ? engine::tuning::kLazyEventsPerBucket : engine::tuning::kEventsPerBucket;
    const std::size_t particles_per_slot =
        lazy_calendar_on ? engine::tuning::kLazyParticlesPerSlot : engine::tuning::kParticlesPerSlot;
    double width = finite > 0 && ahead > 0 ? per_bucket * ahead / (static_cast<double>(finite) * finite) : 1.0;
    width = std::max(width, 1e-300);
    std::size_t slots = engine::tuning::kMinCalendarSlots;
    while (slots < size() / particles_per_slot) slots <<= 1;
    auto build = [&](auto& calendar) {
      calendar.reset(size(), now, width, slots);
      for (std::size_t i = 0; i < size(); ++i) calendar.update(static_cast<std::int32_t>(i), C[i].event_time);
    };
    if (lazy_calendar_on) build(lazy_calendar);
    else build(list_calendar);
  }

  // ---- neighbour lists (engine/neighbour_lists.hpp) ----
  void cell_insert(std::int32_t i) {
    Cold& c = C[i];
    lists.cell_insert(i, lists.cell_of(c.centre_x, c.centre_y), c.centre_x, c.centre_y, c.species, c.slot);
  }
  // i has moved `shell` from its list centre: re-centre and rebuild its list.
  void update_list(std::int32_t i) {
    Hot& p = H[i];
    Cold& pc = C[i];
    const double x = engine::wrap(x_now(p), Lx), y = engine::wrap(y_now(p), Ly);
    set_position_now(p, x, y);
    const double old_x = pc.centre_x, old_y = pc.centre_y;
    pc.centre_x = x;
    pc.centre_y = y;
    lists.recentre(i, old_x, old_y, x, y, pc.species, pc.slot, C, size());
    if (hit_entry.size() < lists.stride() + engine::kVectorScanSlack) size_scratch();  // the lists grew
    ++stats.list_updates;
  }

  void size_scratch() {  // a full list, and the vector pass's writes past its hits
    for (auto* v : {&hit_c, &hit_b, &hit_disc}) v->resize(lists.stride() + engine::kVectorScanSlack);
    hit_entry.resize(lists.stride() + engine::kVectorScanSlack);
  }

  // Where p is now (the records hold positions at t_origin).
  double x_now(const Hot& p) const { return p.x + p.vx * (now - t_origin); }
  double y_now(const Hot& p) const { return p.y + p.vy * (now - t_origin); }
  // Sets p's record so that it is at (x, y) now with its current velocity; after a velocity
  // change, pass the position now taken before it.
  void set_position_now(Hot& p, double x, double y) const {
    const double d = now - t_origin;
    p.x = x - p.vx * d;
    p.y = y - p.vy * d;
  }
  // Every record's origin moved to now (O(N)); positions are not wrapped, so the lists' image
  // codes, taken from the list centres, stay right.
  void rebase() {
    const double d = now - t_origin;
    for (Hot& p : H) {
      p.x += p.vx * d;
      p.y += p.vy * d;
    }
    t_origin = now;
  }

  // Starts loading the hot records of i's listed neighbours (a hint only).
  void prefetch_neighbour_records(std::int32_t i) const {
    const std::uint32_t* list = lists.list_of(i) + 1;
    const int n = static_cast<int>(list[-1]);
    for (int k = 0; k < n; ++k) __builtin_prefetch(H.data() + engine::entry_particle(list[k]));
  }

  // ---- prediction ----
  // i's list (its length in n), with every neighbour's hot record already being
  // loaded when the records outgrow the cache: the scans branch unpredictably, and
  // a mispredicted branch would otherwise serialise the cache misses. Below that
  // size the prefetch loop is pure overhead (tuning::kPrefetchRecordsAbove).
  const std::uint32_t* prefetched_list(std::int32_t i, int& n) const {
    const std::uint32_t* list = lists.list_of(i) + 1;
    n = static_cast<int>(list[-1]);
    if (prefetch_neighbours)
      for (int k = 0; k < n; ++k) __builtin_prefetch(H.data() + engine::entry_particle(list[k]));
    return list;
  }
  // Neighbour j (list entry `entry`) relative to i at (xi, yi) with velocity
  // (pvx, pvy), both now, in the periodic image the entry names.
  struct Relative {
    double dx, dy, dvx, dvy;
    int species;
  };
  // `d_now` is now - t_origin passed by value: the scans store their hits through pointers the
  // compiler cannot tell from the engine's members, so a member would be reloaded per
  // candidate (as p.vx, p.vy would: the scans take them as values too).
  Relative relative(std::uint32_t entry, double xi, double yi, double pvx, double pvy, double d_now) const {
    const int code = engine::entry_image(entry);
    const Hot& q = engine::entry_record(H.data(), entry);
    return {q.x + q.vx * d_now + (lists.image_x[code] - xi), q.y + q.vy * d_now + (lists.image_y[code] - yi),
            q.vx - pvx, q.vy - pvy, engine::entry_species(entry)};
  }

  // (sigma_a0 s)^2 and (sigma_a1 s)^2: the squared contact distances of species a at diameter
  // scale s (1 except while disks grow or for a frozen shrunken start), once per scan.
  std::array<double, 2> contact_squares(int a, double s) const {
    const double c0 = sigma[a][0] * s, c1 = sigma[a][1] * s;
    return {c0 * c0, c1 * c1};
  }

  // Earliest collision of i (at xi, yi now) with its list neighbours, if earlier
  // than `best`. Each entry's image shift replaces the minimum-image convention.
  template <bool kGrowing>
  void scan_pairs(std::int32_t i, double xi, double yi, double& best, std::uint8_t& type, std::int32_t& partner) const {
    const Hot& p = H[i];
    const int a = C[i].species;
    const double s_now = scale_at(now), d_now = now - t_origin, pvx = p.vx, pvy = p.vy;
    const double* sig_row = sigma[a];
    const std::array<double, 2> contact2 = contact_squares(a, s_now);
    int n;
    const std::uint32_t* list = prefetched_list(i, n);
    for (int k = 0; k < n; ++k) {
      const auto [dx, dy, dvx, dvy, species] = relative(list[k], xi, yi, pvx, pvy, d_now);
      double t;
      if constexpr (!kGrowing) {
        const engine::FixedPair pair = engine::fixed_pair(dx, dy, dvx, dvy, contact2[species]);
        if (!engine::may_collide_before(pair, best)) continue;
        t = engine::fixed_contact_time(pair);
      } else {
        if (!engine::growing_contact_time(dx, dy, dvx, dvy, sig_row[species], s_now, rate, t)) continue;
      }
      const bool earlier = t < best;
      best = earlier ? t : best;
      partner = earlier ? engine::entry_particle(list[k]) : partner;
    }
    if (partner >= 0) type = engine::kCollision;
  }

  // The branch-free first pass of the compacting scans: every entry's pair test, kept in the
  // hit arrays (c, b, disc, partner) and counted when it may collide before bound(j).
  template <class Bound>
  int collect_hits(const std::uint32_t* entries, int n, double xi, double yi, double pvx, double pvy, double d_now,
                   const std::array<double, 2>& contact2, Bound bound) const {
    double* c = hit_c.data();
    double* b = hit_b.data();
    double* disc = hit_disc.data();
    std::uint32_t* hit = hit_entry.data();
    int hits = 0;
    for (int k = 0; k < n; ++k) {
      const auto [dx, dy, dvx, dvy, species] = relative(entries[k], xi, yi, pvx, pvy, d_now);
      const engine::FixedPair pair = engine::fixed_pair(dx, dy, dvx, dvy, contact2[species]);
      c[hits] = pair.c;
      b[hits] = pair.b;
      disc[hits] = pair.disc;
      hit[hits] = entries[k];
      hits += static_cast<int>(engine::may_collide_before(pair, bound(engine::entry_particle(entries[k]))));
    }
    return hits;
  }

  // scan_pairs<false> in two passes (fixed diameters): the first tests every
  // candidate without a branch and keeps the hits (approaching, real root,
  // possibly before the starting `best`); the second computes their times,
  // independent square roots that pipeline. One loop exit to mispredict instead
  // of a coin flip per candidate. The same kernel (engine/pair_kernel.hpp) as
  // scan_pairs, re-tested against the current best: the same result bit for bit.
  void scan_pairs_compacting(std::int32_t i, double xi, double yi, double& best, std::uint8_t& type,
                             std::int32_t& partner) const {
    const Hot& p = H[i];
    const double s_now = scale_at(now), d_now = now - t_origin, pvx = p.vx, pvy = p.vy;
    const std::array<double, 2> contact2 = contact_squares(C[i].species, s_now);
    int n;
    const std::uint32_t* list = prefetched_list(i, n);
    const double best0 = best;
    const int hits = vector_scan ? engine::collect_hits_vector(list, n, H.data(), lists.image_x, lists.image_y, xi, yi, pvx,
                                                               pvy, d_now, contact2.data(), best0, hit_c.data(),
                                                               hit_b.data(), hit_disc.data(), hit_entry.data())
                                 : collect_hits(list, n, xi, yi, pvx, pvy, d_now, contact2,
                                                [best0](std::int32_t) { return best0; });
    const double* c = hit_c.data();
    const double* b = hit_b.data();
    const double* disc = hit_disc.data();
    const std::uint32_t* hit = hit_entry.data();
    for (int h = 0; h < hits; ++h) {
      const engine::FixedPair pair{c[h], b[h], disc[h]};
      const double t = engine::fixed_contact_time(pair);
      // scan_pairs' own test with the current best (a hit already approaches with a
      // real root), so both accept the same hits even where rounding could split
      // "t < best" from the kernel's bound.
      const bool earlier = engine::before_bound(pair, best) & (t < best);
      best = earlier ? t : best;
      partner = earlier ? engine::entry_particle(hit[h]) : partner;
    }
    if (partner >= 0) type = engine::kCollision;
  }

  bool compacting_scan() const {
    return pair_scan == engine::PairScan::compacting || pair_scan == engine::PairScan::vector ||
           (pair_scan == engine::PairScan::automatic && model.gamma <= 0.0);
  }

  void predict(std::int32_t i) {
    const Hot& p = H[i];
    Cold& pc = C[i];
    const double xi = x_now(p), yi = y_now(p);
    double best = engine::kInf;
    std::uint8_t type = engine::kNoEvent;
    std::int32_t partner = -1;
    const double kick_time = kick_time_of(pc);
    if (kick_time - now < best) {
      best = kick_time - now;
      type = engine::kKick;
    }
    if (rate != 0.0) scan_pairs<true>(i, xi, yi, best, type, partner);
    else if (compacting_scan()) scan_pairs_compacting(i, xi, yi, best, type, partner);
    else scan_pairs<false>(i, xi, yi, best, type, partner);
    finish_prediction(i, xi, yi, best, type, partner, kick_time);
  }

  // The end of a prediction of i (at xi, yi now), its earliest collision or kick in
  // `best` from now: the list-exit test, then the event.
  void finish_prediction(std::int32_t i, double xi, double yi, double best, std::uint8_t type, std::int32_t partner,
                         double kick_time) {
    const Hot& p = H[i];
    Cold& pc = C[i];
    // Does i leave the disk of radius `shell` around its list centre before then?
    // The disk is convex: if i is inside it now and at `best`, it stays inside
    // in between, and the exit time (a square root) is not needed.
    const double rx = xi - pc.centre_x, ry = yi - pc.centre_y;
    const double ex = rx + p.vx * best, ey = ry + p.vy * best;
    if (!(ex * ex + ey * ey < shell * shell)) {  // also when best = inf
      const double v2 = p.vx * p.vx + p.vy * p.vy;
      if (v2 > 0.0) {
        const double b = rx * p.vx + ry * p.vy;
        const double room = shell * shell - (rx * rx + ry * ry);
        double exit = 0.0;
        if (room > 0.0) {
          const double root = std::sqrt(b * b + v2 * room);
          exit = b >= 0.0 ? room / (b + root) : (root - b) / v2;  // the positive root, without cancellation
        }
        if (exit < best || type == engine::kNoEvent) {
          best = exit;
          type = engine::kListUpdate;
          partner = -1;
        }
      }
    }
    pc.event_type = type;
    pc.partner = partner;
    pc.predicted_at = stamp;
    pc.event_time = type == engine::kKick ? kick_time : now + best;
  }

  void integrate_kinetic() {
    const double dt = now - kinetic_time;
    stats.kinetic_time_integral[0] += kinetic[0] * dt;
    stats.kinetic_time_integral[1] += kinetic[1] * dt;
    kinetic_time = now;
  }
  // Exact kinetic energies from the velocities, summed in id order: a restored state (saved in
  // cell order) gets the same bits as the run that wrote it.
  void recompute_kinetic() {
    std::vector<double> by_id(size());
    std::vector<std::uint8_t> species(size());
    for (size_t i = 0; i < size(); ++i) {
      const Hot& p = H[i];
      by_id[C[i].id] = 0.5 * (p.vx * p.vx + p.vy * p.vy) / inv_mass[C[i].species];
      species[C[i].id] = C[i].species;
    }
    kinetic[0] = kinetic[1] = 0.0;
    for (size_t k = 0; k < size(); ++k) kinetic[species[k]] += by_id[k];
  }

  // ---- event handlers ----
  void collide(std::int32_t i, std::int32_t j) {
    Hot& p = H[i];
    Hot& q = H[j];
    const double px = x_now(p), py = y_now(p), qx = x_now(q), qy = y_now(q);
    double dx = qx - px, dy = qy - py;
    if (dx > 0.5 * Lx) dx -= Lx; else if (dx < -0.5 * Lx) dx += Lx;
    if (dy > 0.5 * Ly) dy -= Ly; else if (dy < -0.5 * Ly) dy += Ly;
    const double r = std::sqrt(dx * dx + dy * dy);
    const int a = C[i].species, b = C[j].species;
    // Every collision is at contact (up to the round-off of its predicted time). A pair elsewhere
    // means an event taken as current that was not (a broken stale test): nothing later would
    // notice, so the run stops here rather than carry on with a wrong trajectory.
    if (const double contact = sigma[a][b] * scale_at(now); !(std::abs(r - contact) <= 1e-6 * contact)) {
      std::ostringstream m;
      m.precision(17);
      m << "internal error at t = " << now << ": particles " << C[i].id << " and " << C[j].id
        << " collide at distance " << r << ", not at their contact distance " << contact
        << " (an outdated event was taken as current; please report)";
      throw SimulationError(m.str());
    }
    const double nx = dx / r, ny = dy / r;  // from i to j
    const double un = (q.vx - p.vx) * nx + (q.vy - p.vy) * ny;  // < 0 when approaching
    const double mred = reduced_mass[a][b];
    double impulse;  // J: v_i -= J/m_i n, v_j += J/m_j n
    if (rate == 0.0) {
      if (un >= 0.0) {
        // Prediction and this test disagree at round-off (a t = 0 event of a pair that
        // is not approaching): no impulse; both are marked changed so the partners' other
        // events are re-predicted. If the predictor sees the same t = 0 contact again, this
        // repeats at one time: check_rate counts such void events and ends the run.
        velocity_changed(i);
        velocity_changed(j);
        return;
      }
      double alpha_eff = alpha[a][b];
      if (alpha_eff < 1.0 && -un < guard_velocity) {
        alpha_eff = 1.0;  // inelastic-collapse guard (docs/sampler.md §4)
        ++stats.guarded_elastic;
      }
      // g'.n = -alpha g.n + 2 Delta (Delta model; Delta = 0 otherwise).
      impulse = -(1.0 + alpha_eff) * mred * un + delta_impulse[a][b];
    } else {
      // Growing disks: reflect the normal velocity in the frame of the growing contact.
      const double grow = sigma[a][b] * rate;
      if (un - grow >= 0.0) {
        velocity_changed(i);  // as above: no impulse, no endless t = 0 re-prediction
        velocity_changed(j);
        return;
      }
      impulse = 2.0 * mred * (grow - un);
    }
    const double ia = impulse * inv_mass[a], ib = impulse * inv_mass[b];
    // m_a (v^2 - v'^2)/2 = J (v_p.n) - J^2 / (2 m_a), and for q with the opposite impulse.
    const double vpn = p.vx * nx + p.vy * ny, vqn = q.vx * nx + q.vy * ny;
    const double loss_p = impulse * (vpn - 0.5 * ia), loss_q = -impulse * (vqn + 0.5 * ib);
    stats.energy_loss[2 * a + b] += loss_p;
    stats.energy_loss[2 * b + a] += loss_q;
    integrate_kinetic();
    kinetic[a] -= loss_p;
    kinetic[b] -= loss_q;
    p.vx -= ia * nx;
    p.vy -= ia * ny;
    q.vx += ib * nx;
    q.vy += ib * ny;
    set_position_now(p, px, py);
    set_position_now(q, qx, qy);
    velocity_changed(i);
    velocity_changed(j);
    const int pair = pair_index(a, b);
    ++stats.collisions[pair];
    stats.virial[pair] += r * impulse;
  }

  // Scratch of global_kick: each particle's earliest collision so far and its partner.
  std::vector<double> batch_best;
  std::vector<std::int32_t> batch_partner;
  std::vector<std::uint32_t> batch_later;  // one list's entries with a later index

  // Synchronous kicks (every particle at k dt): the kick event that comes out first
  // (all the others are at the same time: predictions are bounded by it) kicks every
  // particle and re-predicts them all at once, each listed pair tested once instead
  // of once from each side (docs/sampler.md §3). The same OU step and normals per
  // particle as N single kicks; events then follow from the all-kicked state.
  void global_kick() {
    const auto n = static_cast<std::int32_t>(size());
    for (std::int32_t i = 0; i < n; ++i) kick(i);
    if (rate != 0.0 || !batched_kick_prediction) {  // growing disks (never with a bath in practice), or the reference
      for (std::int32_t i = 0; i < n; ++i) predict(i);
      queue_build();
      return;
    }
    batch_best.resize(size());
    batch_partner.resize(size());
    batch_later.resize(lists.stride());
    const double horizon = kick_time_of(C[0]) - now;  // every particle's next kick
    std::fill(batch_best.begin(), batch_best.end(), horizon);
    std::fill(batch_partner.begin(), batch_partner.end(), -1);
    double* best = batch_best.data();
    std::int32_t* partner = batch_partner.data();
    const double s_now = scale_at(now), d_now = now - t_origin;
    for (std::int32_t i = 0; i < n; ++i) {
      const Hot& p = H[i];
      const double xi = x_now(p), yi = y_now(p), pvx = p.vx, pvy = p.vy;
      const std::array<double, 2> contact2 = contact_squares(C[i].species, s_now);
      int m;
      const std::uint32_t* list = prefetched_list(i, m);
      // Three branch-free passes, as in scan_pairs_compacting (whether j > i and whether a
      // pair may collide are coin flips): the later neighbours, their pair tests, the hits.
      std::uint32_t* later = batch_later.data();
      int n_later = 0;
      for (int k = 0; k < m; ++k) {
        later[n_later] = list[k];
        n_later += static_cast<int>(engine::entry_particle(list[k]) > i);
      }
      const double best_i0 = best[i];
      const int hits = collect_hits(later, n_later, xi, yi, pvx, pvy, d_now, contact2,
                                    [best_i0, best](std::int32_t j) { return std::max(best_i0, best[j]); });
      const double* c = hit_c.data();
      const double* b = hit_b.data();
      const double* disc = hit_disc.data();
      const std::uint32_t* hit = hit_entry.data();
      double best_i = best_i0;
      std::int32_t partner_i = partner[i];
      for (int h = 0; h < hits; ++h) {
        const engine::FixedPair pair{c[h], b[h], disc[h]};
        const double t = engine::fixed_contact_time(pair);
        const std::int32_t j = engine::entry_particle(hit[h]);
        const bool for_i = engine::before_bound(pair, best_i) & (t < best_i);
        best_i = for_i ? t : best_i;
        partner_i = for_i ? j : partner_i;
        const bool for_j = engine::before_bound(pair, best[j]) & (t < best[j]);
        best[j] = for_j ? t : best[j];
        partner[j] = for_j ? i : partner[j];
      }
      best[i] = best_i;
      partner[i] = partner_i;
    }
    for (std::int32_t i = 0; i < n; ++i)
      finish_prediction(i, x_now(H[i]), y_now(H[i]), best[i], partner[i] >= 0 ? engine::kCollision : engine::kKick, partner[i],
                        kick_time_of(C[i]));
    queue_build();
  }

  void kick(std::int32_t i) {
    Hot& p = H[i];
    Cold& c = C[i];
    const double x = x_now(p), y = y_now(p);
    detail::CounterNormals normal(seed, detail::Stream::bath_kick, c.id, c.kick_index);
    const double n1 = normal.next(), n2 = normal.next();
    const double sd = kick_sd[c.species];
    const double v2 = p.vx * p.vx + p.vy * p.vy;
    p.vx = p.vx * decay + sd * n1;  // exact Ornstein-Uhlenbeck update (docs/sampler.md Eq. S1)
    p.vy = p.vy * decay + sd * n2;
    set_position_now(p, x, y);
    integrate_kinetic();
    kinetic[c.species] += 0.5 * (p.vx * p.vx + p.vy * p.vy - v2) / inv_mass[c.species];
    velocity_changed(i);
    ++c.kick_index;
    ++stats.kicks;
  }

  // The speed scale of the run, sqrt(T / m_L) with T the larger of T_b and the kinetic
  // temperature: rates are judged in units of sigma_L / that speed, so the runaway test
  // means the same at any T_b (velocities are in raw units of sqrt(T_b / m)). From the kinetic
  // energies the events keep (exact up to round-off), not a pass over the particles: the rate
  // check runs at the end of every run_until, and at N = 10^6 an O(N) pass there cost a short
  // run several per cent. The check only decides whether a run is a runaway: no event depends on it.
  double thermal_speed() const {
    const double T = std::max(model.bath_temperature, (kinetic[0] + kinetic[1]) / static_cast<double>(size()));
    return std::sqrt(T * inv_mass[1]);
  }

  // The largest speed a configuration handed to the engine may hold (docs/sampler.md §7).
  double speed_bound(int species) const { return 1e6 * std::sqrt(model.bath_temperature / model.mass(species)); }

  void check_rate() {
    const double elapsed = now - time_at_check;
    const std::uint64_t collisions = stats.total_collisions() - collisions_at_check;
    // Every event but the bath's kicks (their rate is 1/dt per particle): collisions and what comes
    // with them (list updates, stale events, and void contacts: a pair at contact that the predictor
    // and the collision rule see on opposite sides of round-off, as when an inelastic collapse has
    // driven its normal velocity to ~1e-17; it repeats at one time, no collision counted, and
    // without this the run never ends).
    // Kick events: a synchronous kick is one event that kicks every particle.
    const std::uint64_t kicks = (stats.kicks - kicks_at_check) / (synchronous_kicks() ? size() : 1);
    const std::uint64_t events = std::max(collisions, events_since_check > kicks ? events_since_check - kicks : 0);
    const double limit = rate_limit * thermal_speed() / sigma[1][1] * static_cast<double>(size()) * elapsed;
    // A check sees at most kCheckEvents events: a floor of 100 N alone would never be passed at
    // N > 10 485, so it is capped at half of them.
    const std::uint64_t floor = std::min<std::uint64_t>(100 * size(), engine::tuning::kCheckEvents / 2);
    if (static_cast<double>(events) > limit && events > floor) {
      std::ostringstream m;
      m << "collision rate runaway at t = " << now << ": " << collisions << " collisions";
      if (events > collisions) m << " and " << events - collisions << " other events (void contacts at round-off, list updates)";
      m << " in " << elapsed << " time units for " << size() << " particles (limit " << rate_limit
        << " per particle per sigma_L / sqrt(T / m_L)). "
        << (rate != 0.0 ? "The growing disks jammed: the target area fraction is not reachable from this start."
                        : "Inelastic collapse: raise --elastic-threshold or alpha.");
      throw SimulationError(m.str());
    }
    events_since_check = 0;
    collisions_at_check = stats.total_collisions();
    kicks_at_check = stats.kicks;
    time_at_check = now;
  }

  // Relabels particles in cell order (see events_since_renumber); the rebase rounds positions
  // anew, so the schedule is part of the trajectory (deterministic, saved with the state).
  // Particle k's records become those of particle order[k] (indices inside them are the caller's).
  void permute_records(const std::vector<std::int32_t>& order) {
    engine::AlignedVector<Hot> H2(order.size());
    engine::AlignedVector<Cold> C2(order.size());
    for (size_t k = 0; k < order.size(); ++k) H2[k] = H[order[k]], C2[k] = C[order[k]];
    H.swap(H2);
    C.swap(C2);
  }

  void renumber() {
    const std::int32_t n = static_cast<std::int32_t>(size());
    const std::vector<std::int32_t> order = lists.cell_order();  // new -> old
    std::vector<std::int32_t> new_index(n);
    for (std::int32_t k = 0; k < n; ++k) new_index[order[k]] = k;
    for (std::int32_t k = 0; k < n; ++k)
      if (C[k].partner >= 0) C[k].partner = new_index[C[k].partner];
    lists.relabel(order, new_index);
    permute_records(order);
    rebase();
    queue_build();  // ties are broken by index: rebuild for the new labels
    events_since_renumber = 0;
  }

  void run_until(double t_stop) {
    if (!(t_stop >= now)) throw ParameterError("time", t_stop, "[now, inf) with now = " + std::to_string(now));
    // Cells are sized for contact distances at scale 1: growth must stop there.
    if (rate > 0.0 && scale_at(t_stop) > 1.0 + 1e-12)
      throw ParameterError("time", t_stop, "[now, " + std::to_string(t_ref + (1.0 - scale_ref) / rate) +
                                                "]: the growing disks would exceed their full size");
    interrupted = false;
    if (!(lazy_calendar_on ? run_events(lazy_calendar, t_stop) : run_events(list_calendar, t_stop))) return;
    now = t_stop;
    integrate_kinetic();
    if (events_since_check > 0 && now > time_at_check) check_rate();
  }

  // The events up to t_stop from `calendar`; false when the stop flag ended them early.
  template <class Calendar>
  bool run_events(Calendar& calendar, double t_stop) {
    while (true) {
      if (calendar.next_time() > t_stop) break;
      const std::int32_t i = calendar.next_particle();
      // Memory latency, not arithmetic, bounds this loop once N outgrows the
      // cache: start the loads this event and the likely next ones will need.
      __builtin_prefetch(&H[i]);
      __builtin_prefetch(lists.list_of(i));
      // The likely next events' particles: cold record, hot record and list (tuning.hpp).
      for (std::size_t k = 1; k <= engine::tuning::kUpcomingPrefetch; ++k)
        if (const std::int32_t u = calendar.upcoming_particle(k); u >= 0) {
          __builtin_prefetch(&C[u]);
          if (prefetch_upcoming_records) {
            __builtin_prefetch(&H[u]);
            __builtin_prefetch(lists.list_of(u));
          }
        }
      Cold& pc = C[i];
      now = pc.event_time;
      ++stamp;  // this event's (see stale)
      switch (pc.event_type) {
        case engine::kCollision: {
          const std::int32_t j = pc.partner;
          __builtin_prefetch(lists.list_of(j));
          __builtin_prefetch(&C[j], 1);
          calendar.prefetch(i);
          calendar.prefetch(j);
          if (stale(pc, C[j])) {  // the partner moved differently since
            ++stats.stale_events;
            predict(i);
            queue_update(calendar, i);
            break;
          }
          collide(i, j);
          if (!prefetch_calendar) {
            predict(i);
            queue_update(calendar, i);
            predict(j);
            queue_update(calendar, j);
            break;
          }
          // Past the last-level cache (tuning.hpp): both predictions before either calendar update
          // (the same events: a prediction reads no calendar), so the links of the partner's bucket
          // neighbours and of the new buckets' heads load behind the predictions' work.
          calendar.prefetch_unlink(j);
          if (prefetch_neighbours_ahead) prefetch_neighbour_records(j);  // read by predict(j), after predict(i)
          predict(i);
          calendar.prefetch_bucket(C[i].event_time);
          predict(j);
          calendar.prefetch_bucket(C[j].event_time);
          calendar.prefetch_bucket_head(C[i].event_time);
          calendar.prefetch_bucket_head(C[j].event_time);
          queue_update(calendar, i);
          queue_update(calendar, j);
          break;
        }
        case engine::kListUpdate:
          update_list(i);
          predict(i);
          queue_update(calendar, i);
          break;
        case engine::kKick:
          if (synchronous_kicks()) {
            global_kick();
            break;
          }
          kick(i);
          predict(i);
          queue_update(calendar, i);
          break;
        default:
          predict(i);
          queue_update(calendar, i);
      }
      if (++events_since_check >= engine::tuning::kCheckEvents) {
        check_rate();
        if (interrupt && interrupt->load()) {
          interrupted = true;  // stop at this event's time; the caller decides what to do
          integrate_kinetic();
          return false;
        }
      }
      if (++events_since_renumber >= renumber_every()) renumber();
      // Past the last-level cache (tuning.hpp): the next event's particle, whose list this
      // event's start asked for, will scan its neighbours' hot records: start loading them.
      if (prefetch_neighbours_ahead)
        if (const std::int32_t u = calendar.upcoming_particle(0); u >= 0) prefetch_neighbour_records(u);
      if (++events_since_normalized >= stamp_horizon) normalize_stamps(calendar);
    }
    return true;
  }

  // Everything at `now`: list centres at the positions, cells and lists built
  // anew, every event predicted, the queue rebuilt. Depends only on the particle
  // order and state, so a resumed run rebuilds exactly what the original did.
  void rebuild() {
    const auto n = static_cast<std::int32_t>(size());
    prefetch_neighbours = prefetch_request >= 0 ? prefetch_request == 1
                                                : size() * sizeof(Hot) > engine::tuning::kPrefetchRecordsAbove;
    prefetch_calendar = calendar_prefetch_request >= 0
                            ? calendar_prefetch_request == 1
                            : size() * (sizeof(Hot) + sizeof(Cold)) > engine::tuning::kPrefetchCalendarAbove;
    lazy_calendar.set_look_ahead(prefetch_calendar);
    prefetch_neighbours_ahead = neighbours_ahead_request >= 0
                                    ? neighbours_ahead_request == 1
                                    : size() * (sizeof(Hot) + sizeof(Cold)) > engine::tuning::kPrefetchNeighboursAheadAbove;
    lazy_calendar_on = lazy_calendar_request >= 0
                           ? lazy_calendar_request == 1
                           : size() * (sizeof(Hot) + sizeof(Cold)) > engine::tuning::kLazyCalendarAbove;
    std::vector<std::int32_t> cell(n), first(lists.cell_count() + 1, 0);
    for (std::int32_t i = 0; i < n; ++i) {
      Hot& p = H[i];
      p.x = engine::wrap(x_now(p), Lx);
      p.y = engine::wrap(y_now(p), Ly);
      cell[i] = lists.cell_of(p.x, p.y);
      ++first[cell[i] + 1];
    }
    t_origin = now;
    // Particles in cell order (a stable counting sort): neighbours near in memory
    // from the start, not only after the first renumbering.
    for (size_t c = 0; c < lists.cell_count(); ++c) first[c + 1] += first[c];
    std::vector<std::int32_t> order(n);
    for (std::int32_t i = 0; i < n; ++i) order[first[cell[i]]++] = i;
    permute_records(order);
    lists.clear_cells();
    for (std::int32_t i = 0; i < n; ++i) {
      C[i].centre_x = H[i].x;
      C[i].centre_y = H[i].y;
      cell_insert(i);
    }
    events_since_renumber = 0;
    lists.clear_lists(size());
    for (std::int32_t i = 0; i < n; ++i) lists.collect(i, C[i].centre_x, C[i].centre_y, C[i].species, true, size());
    size_scratch();
    // Fresh stamps: every change before the predictions below.
    stamp = 0;
    events_since_normalized = 0;
    for (Cold& c : C) c.changed_at = 0;
    for (std::int32_t i = 0; i < n; ++i) predict(i);
    queue_build();
    integrate_kinetic();  // with the energies of the interval that ends here
    recompute_kinetic();
    events_since_check = 0;
    collisions_at_check = stats.total_collisions();
    kicks_at_check = stats.kicks;
    time_at_check = now;
  }

  void positions_now(std::vector<double>& x, std::vector<double>& y) const {
    x.resize(size());
    y.resize(size());
    for (size_t i = 0; i < size(); ++i) {
      const Hot& p = H[i];
      x[i] = engine::wrap(x_now(p), Lx);
      y[i] = engine::wrap(y_now(p), Ly);
    }
  }
};

}  // namespace granmix::sim
