// The EDMD engine (docs/sampler.md §2-4): one predicted event per particle
// (collision, neighbour-list update or bath kick) kept in an event calendar,
// lazy invalidation through per-particle collision counters, symmetric
// neighbour lists with a shell (cells are used only to rebuild a list), lazy
// positions (each particle has its own time).
#include "granmix/sim/simulation.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "binary_io.hpp"
#include "event_calendar.hpp"
#include "random.hpp"

namespace granmix::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
enum EventType : std::uint8_t { kNoEvent = 0, kCollision = 1, kListUpdate = 2, kKick = 3 };
// v3: the bath kicks draw ziggurat normals; a v2 state resumed here would continue
// with another noise stream than the run that wrote it, so it is refused.
// v5: CollisionStatistics carries the kinetic-energy time integral.
constexpr char kStateMagic[] = "granmix-sim-state-v5";

double wrap(double x, double L) {
  while (x >= L) x -= L;
  while (x < 0.0) x += L;
  if (x >= L) x = 0.0;  // -tiny + L rounded up to L
  return x;
}

// The data a pair prediction reads, packed into 48 bytes (docs/sampler.md §2).
struct Hot {
  double x, y, vx, vy;  // state at the particle's own time t
  double t;
  // Bumped when the velocity changes: invalidates partners' events. Kept here, not
  // in Cold, because a prediction reads it for the partner it just scanned.
  std::uint32_t counter;
  std::uint8_t species;
  std::uint8_t pad[3];
};
static_assert(sizeof(Hot) == 48);

// Everything else, one cache line (its cell is that of the list centre, computed).
struct alignas(64) Cold {
  double event_time;
  double kick_phase;  // next bath kick at (kick_index + kick_phase) dt: the phase kept, not redrawn per kick
  double centre_x, centre_y;  // where the neighbour list was built (docs/sampler.md §2)
  std::uint64_t kick_index;
  std::uint32_t id;
  std::int32_t partner;
  std::uint32_t partner_counter;
  std::int32_t slot;  // index within the cell's member array
  std::uint8_t event_type;
};
static_assert(sizeof(Cold) == 64);



// Cache-line-aligned storage (the neighbour lists: one list, one line).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{64})); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t{64}); }
  friend bool operator==(const CacheLineAllocator&, const CacheLineAllocator&) { return true; }
};
template <class T>
using AlignedVector = std::vector<T, CacheLineAllocator<T>>;

struct CellEntry {
  double x = 0, y = 0;  // list centre
  std::int32_t index = -1;
  std::int32_t species = 0;
};

// A neighbour-list entry: the neighbour's index and which periodic image of it
// (code = (sx + 1) + 3 (sy + 1), shift = (sx Lx, sy Ly)); the partner's entry
// for this particle carries the opposite image, 8 - code.
constexpr int kImageBits = 4;
constexpr std::uint32_t kImageMask = (1u << kImageBits) - 1;
constexpr std::int64_t kMaxParticles = std::int64_t{1} << (32 - kImageBits);
std::uint32_t list_entry(std::int32_t j, int code) { return (static_cast<std::uint32_t>(j) << kImageBits) | code; }
std::int32_t entry_particle(std::uint32_t entry) { return static_cast<std::int32_t>(entry >> kImageBits); }

// Half the neighbour-list shell, in units of the largest contact distance
// (docs/sampler.md §2): a list holds every pair whose list centres are closer
// than sigma_ij + 2 d, and a particle rebuilds its list when it has moved d from
// its centre. Dense states want a thin shell (few candidates), dilute ones a
// thick one (few rebuilds); measured in bench/README.md.
double default_shell(double area_fraction) {
  if (area_fraction >= 0.75) return 0.2;  // keeps dense lists within one cache line (15 entries)
  return std::clamp(0.3 + 2.0 * (0.6 - area_fraction), 0.3, 0.6);
}

}  // namespace

struct Simulation::Engine {
  ModelParameters model;
  std::uint64_t seed = 0;
  double Lx = 0, Ly = 0;
  double now = 0;
  // diameter scale s(t) = scale_ref + rate (t - t_ref)
  double scale_ref = 1.0, rate = 0.0, t_ref = 0.0;
  std::vector<Hot> H;
  AlignedVector<Cold> C;
  detail::EventCalendar calendar;
  // Neighbour lists: particle i's list is the cache-line-aligned block
  // neighbours[i * list_stride ..): its length, then its entries.
  AlignedVector<std::uint32_t> neighbours;
  std::size_t list_stride = 16;
  double shell = 0.0;  // d: the displacement that triggers a list update
  double shell_request = 0.0;  // d / sigma_max asked for by set_list_shell, 0: default
  bool synchronous_kicks = false;  // see Simulation::set_synchronous_kicks
  bool prefetch_neighbours = true;  // see prefetched_list
  Simulation::PairScan pair_scan = Simulation::PairScan::automatic;
  // Scratch of scan_pairs_compacting, room for one full list (size_scratch).
  mutable std::vector<double> hit_buffer;
  mutable std::vector<std::int32_t> hit_index;
  double list_cutoff2[2][2]{};  // (sigma_ij + 2 d)^2, with a round-off margin
  double image_x[9]{}, image_y[9]{};
  // cells of list centres, at least the largest list cutoff wide
  int ncx = 0, ncy = 0;
  double wx = 0, wy = 0;
  // Members of cell c: members[c * capacity .. + count[c]), each with its list
  // centre and species inline, so a list rebuild scans contiguous memory.
  std::vector<CellEntry> members;
  std::vector<std::int32_t> count;
  int capacity = 8;
  std::vector<std::array<std::int32_t, 9>> stencil;
  std::vector<std::array<std::uint8_t, 9>> stencil_image;  // image code of each stencil cell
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
  double rate_limit = 2e5;  // collisions per particle per sigma_L / thermal_speed()
  std::uint64_t events_since_check = 0, collisions_at_check = 0;
  double time_at_check = 0.0;
  // Renumbering particles in cell order keeps neighbours close in memory. It is a
  // pure relabelling (events, partners, lists and the event queue are remapped, nothing
  // is re-predicted), done every `renumber_every` events: deterministic, and saved
  // with the state so a resumed run renumbers at the same events.
  std::uint64_t events_since_renumber = 0;

  std::size_t size() const { return H.size(); }
  std::uint64_t renumber_every() const { return 64ULL * H.size(); }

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
  }

  void set_cells() {
    // From the species counts, not a sum over particles: independent of their order
    // (a restored state, saved in cell order, must choose the same shell).
    std::size_t n_large = 0;
    for (const Hot& p : H) n_large += p.species;
    const double occupied = 0.25 * M_PI *
                            (static_cast<double>(size() - n_large) * sigma[0][0] * sigma[0][0] +
                             static_cast<double>(n_large) * sigma[1][1] * sigma[1][1]);
    const double sigma_max = model.max_contact_distance();
    const double wanted = (shell_request > 0.0 ? shell_request : default_shell(occupied / (Lx * Ly))) * sigma_max;
    // A small box may not fit 3 x 3 cells of sigma_max + 2 d: thin the shell to fit.
    shell = std::min(wanted, 0.5 * (std::min(Lx, Ly) / 3.0 / 1.0001 - sigma_max) * (1.0 - 1e-9));
    if (shell < 0.02 * sigma_max) shell = std::min(wanted, 0.02 * sigma_max);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        const double r = sigma[a][b] + 2.0 * shell * (1.0 + 1e-6);
        list_cutoff2[a][b] = r * r;
      }
    for (int code = 0; code < 9; ++code) {
      image_x[code] = (code % 3 - 1) * Lx;
      image_y[code] = (code / 3 - 1) * Ly;
    }
    const double w = (sigma_max + 2.0 * shell) * 1.0001;
    ncx = static_cast<int>(std::floor(Lx / w));
    ncy = static_cast<int>(std::floor(Ly / w));
    if (ncx < 3 || ncy < 3) {
      std::ostringstream m;
      m << "box " << Lx << " x " << Ly << " is too small for cell lists (needs at least 3 x 3 cells of "
        << w << "); use more particles";
      throw ParameterError("N", static_cast<double>(size()), "(larger: " + m.str() + ")");
    }
    wx = Lx / ncx;
    wy = Ly / ncy;
    const size_t cells = static_cast<size_t>(ncx) * ncy;
    count.assign(cells, 0);
    members.assign(cells * capacity, CellEntry{});
    stencil.assign(cells, {});
    stencil_image.assign(cells, {});
    for (int cy = 0; cy < ncy; ++cy)
      for (int cx = 0; cx < ncx; ++cx) {
        const int c = cy * ncx + cx;
        int k = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx, ++k) {
            stencil[c][k] = ((cy + dy + ncy) % ncy) * ncx + (cx + dx + ncx) % ncx;
            const int sx = cx + dx < 0 ? -1 : cx + dx >= ncx ? 1 : 0;
            const int sy = cy + dy < 0 ? -1 : cy + dy >= ncy ? 1 : 0;
            stencil_image[c][k] = static_cast<std::uint8_t>((sx + 1) + 3 * (sy + 1));
          }
      }
  }

  double phase(std::uint32_t id) const {
    if (synchronous_kicks) return 0.0;  // every particle at k dt: a global kick, for benchmarks
    return 1.0 - detail::uniform01(detail::philox(seed, detail::Stream::bath_phase, id, 0).v[0]);  // [0, 1)
  }
  double kick_time_of(const Cold& c) const {
    return model.gamma > 0.0 ? (static_cast<double>(c.kick_index) + c.kick_phase) * model.bath_interval : kInf;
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

  // ---- event queue (event_calendar.hpp) ----
  void queue_update(std::int32_t i) { calendar.update(i, C[i].event_time); }
  double next_event_time() { return calendar.next_time(); }
  std::int32_t next_event_particle() const { return calendar.next_particle(); }
  // Buckets sized for ~kEventsPerBucket events each, from the mean time to the
  // particles' next events; the calendar spans a few such times. Only speed
  // depends on this choice.
  void queue_build() {
    constexpr double kEventsPerBucket = 8.0;
    double ahead = 0.0;
    std::size_t finite = 0;
    for (const Cold& c : C)
      if (std::isfinite(c.event_time)) ahead += c.event_time - now, ++finite;
    double width = finite > 0 && ahead > 0 ? kEventsPerBucket * ahead / (static_cast<double>(finite) * finite) : 1.0;
    width = std::max(width, 1e-300);
    std::size_t slots = 64;
    while (slots < size() / 2) slots <<= 1;
    calendar.reset(size(), now, width, slots);
    for (std::size_t i = 0; i < size(); ++i) calendar.update(static_cast<std::int32_t>(i), C[i].event_time);
  }

  // ---- cells (of list centres) ----
  void grow_cells() {  // a cell is full: double every cell's capacity (rare, O(N))
    const int old_capacity = capacity;
    capacity *= 2;
    std::vector<CellEntry> bigger(count.size() * capacity);
    for (size_t c = 0; c < count.size(); ++c)
      for (int k = 0; k < count[c]; ++k) bigger[c * capacity + k] = members[c * old_capacity + k];
    members.swap(bigger);
  }
  void cell_insert(std::int32_t i, std::int32_t c) {
    if (count[c] == capacity) grow_cells();
    C[i].slot = count[c];
    members[static_cast<size_t>(c) * capacity + count[c]++] = {C[i].centre_x, C[i].centre_y, i, H[i].species};
  }
  void cell_remove(std::int32_t i, std::int32_t c) {  // c: i's cell
    const CellEntry last = members[static_cast<size_t>(c) * capacity + --count[c]];
    members[static_cast<size_t>(c) * capacity + C[i].slot] = last;
    C[last.index].slot = C[i].slot;
  }
  int cell_of(double x, double y) const {
    int cx = static_cast<int>(x / wx), cy = static_cast<int>(y / wy);
    cx = std::clamp(cx, 0, ncx - 1);
    cy = std::clamp(cy, 0, ncy - 1);
    return cy * ncx + cx;
  }

  // ---- neighbour lists ----
  std::uint32_t* list_of(std::int32_t i) { return neighbours.data() + static_cast<size_t>(i) * list_stride; }
  const std::uint32_t* list_of(std::int32_t i) const { return neighbours.data() + static_cast<size_t>(i) * list_stride; }
  void size_scratch() {
    hit_buffer.resize(3 * list_stride);
    hit_index.resize(list_stride);
  }
  void grow_lists() {  // a list is full: double every list's room (rare, O(N))
    const std::size_t old_stride = list_stride;
    list_stride *= 2;
    AlignedVector<std::uint32_t> bigger(size() * list_stride);
    for (size_t i = 0; i < size(); ++i)
      std::copy_n(neighbours.begin() + i * old_stride, 1 + neighbours[i * old_stride], bigger.begin() + i * list_stride);
    neighbours.swap(bigger);
    size_scratch();
  }
  void list_append(std::int32_t i, std::uint32_t entry) {
    if (list_of(i)[0] + 1 == list_stride) grow_lists();
    std::uint32_t* list = list_of(i);
    list[++list[0]] = entry;
  }
  void list_erase(std::int32_t i, std::int32_t j) {  // removes j from i's list
    std::uint32_t* list = list_of(i);
    const std::uint32_t n = list[0];
    for (std::uint32_t k = 1; k <= n; ++k)
      if (entry_particle(list[k]) == j) {
        list[k] = list[n];
        list[0] = n - 1;
        return;
      }
  }
  // Adds every particle whose list centre is within the list cutoff of i's to
  // both lists; with `only_higher`, only partners j > i (the initial build).
  void collect_neighbours(std::int32_t i, bool only_higher) {
    const Cold& pc = C[i];
    const int a = H[i].species;
    const int own = cell_of(pc.centre_x, pc.centre_y);
    const auto& cells = stencil[own];
    const auto& images = stencil_image[own];
    for (int k = 0; k < 9; ++k) {
      const int code = images[k];
      const double ox = image_x[code] - pc.centre_x, oy = image_y[code] - pc.centre_y;
      const CellEntry* list = members.data() + static_cast<size_t>(cells[k]) * capacity;
      for (std::int32_t m = 0; m < count[cells[k]]; ++m) {
        const std::int32_t j = list[m].index;
        if (j == i || (only_higher && j < i)) continue;
        const double dx = list[m].x + ox, dy = list[m].y + oy;
        if (dx * dx + dy * dy >= list_cutoff2[a][list[m].species]) continue;
        list_append(i, list_entry(j, code));
        list_append(j, list_entry(i, 8 - code));
      }
    }
  }
  // i has moved `shell` from its list centre: re-centre and rebuild its list.
  void update_list(std::int32_t i) {
    Hot& p = H[i];
    Cold& pc = C[i];
    advance(p);
    std::uint32_t* list = list_of(i);
    const int old_cell = cell_of(pc.centre_x, pc.centre_y);
    p.x = wrap(p.x, Lx);
    p.y = wrap(p.y, Ly);
    const int c = cell_of(p.x, p.y);
    // The rebuild reads the 3 x 3 cells around c and edits the neighbours' lists:
    // start all those loads now rather than miss on them one by one.
    for (int k = 0; k < 9; ++k) {
      const CellEntry* cell = members.data() + static_cast<size_t>(stencil[c][k]) * capacity;
      __builtin_prefetch(cell);
      __builtin_prefetch(reinterpret_cast<const char*>(cell) + 64);
    }
    for (std::uint32_t k = 1; k <= list[0]; ++k) __builtin_prefetch(list_of(entry_particle(list[k])), 1);
    for (std::uint32_t k = 1; k <= list[0]; ++k) list_erase(entry_particle(list[k]), i);
    list[0] = 0;
    pc.centre_x = p.x;
    pc.centre_y = p.y;
    if (c != old_cell) {
      cell_remove(i, old_cell);
      cell_insert(i, c);
    } else {
      CellEntry& entry = members[static_cast<size_t>(c) * capacity + pc.slot];
      entry.x = p.x;
      entry.y = p.y;
    }
    collect_neighbours(i, false);
    ++stats.list_updates;
  }

  void advance(Hot& p) const {
    const double dt = now - p.t;
    p.x += p.vx * dt;
    p.y += p.vy * dt;
    p.t = now;
  }

  // ---- prediction ----
  // i's list (its length in n), with every neighbour's hot record already being
  // loaded when the records outgrow the cache: the scans branch unpredictably, and
  // a mispredicted branch would otherwise serialise the cache misses. Below that
  // size the prefetch loop is pure overhead (measured: +2-5% without it at
  // N <= 5000, -10% at N = 1e5; bench/README.md).
  const std::uint32_t* prefetched_list(std::int32_t i, int& n) const {
    const std::uint32_t* list = list_of(i) + 1;
    n = static_cast<int>(list[-1]);
    if (prefetch_neighbours)
      for (int k = 0; k < n; ++k) __builtin_prefetch(H.data() + entry_particle(list[k]));
    return list;
  }
  // Neighbour j (list entry `entry`) relative to i at (xi, yi) with velocity
  // (pvx, pvy), both now, in the periodic image the entry names.
  struct Relative {
    double dx, dy, dvx, dvy;
    std::int32_t j;
    int species;
  };
  Relative relative(std::uint32_t entry, double xi, double yi, double pvx, double pvy) const {
    const std::int32_t j = entry_particle(entry);
    const int code = static_cast<int>(entry & kImageMask);
    const Hot& q = H[j];
    const double dtj = now - q.t;
    return {q.x + q.vx * dtj + (image_x[code] - xi), q.y + q.vy * dtj + (image_y[code] - yi), q.vx - pvx, q.vy - pvy,
            j, q.species};
  }

  // Earliest collision of i (at xi, yi now) with its list neighbours, if earlier
  // than `best`. Each entry's image shift replaces the minimum-image convention.
  template <bool kGrowing>
  void scan_pairs(std::int32_t i, double xi, double yi, double& best, std::uint8_t& type, std::int32_t& partner) const {
    const Hot& p = H[i];
    const double s_now = scale_at(now);
    const double* sig_row = sigma[p.species];
    int n;
    const std::uint32_t* list = prefetched_list(i, n);
    for (int k = 0; k < n; ++k) {
      const auto [dx, dy, dvx, dvy, j, species] = relative(list[k], xi, yi, p.vx, p.vy);
      const double b = dx * dvx + dy * dvy;
      const double sig0 = sig_row[species];
      double t;
      if constexpr (!kGrowing) {
        const double sig = sig0 * s_now;  // s_now = 1 except for a frozen shrunken start
        const double Cq = dx * dx + dy * dy - sig * sig;
        const double v2 = dvx * dvx + dvy * dvy;
        const double disc = b * b - v2 * Cq;
        // One branch, not three: whether a candidate approaches is a coin flip the
        // predictor cannot learn. A hit approaches (b < 0), has a real root
        // (disc > 0) and may beat `best` (t >= C / (-2b)). With C <= 0 (a
        // round-off overlap while approaching) the last two hold and t = 0.
        if (!((b < 0.0) & (disc > 0.0) & (Cq < -2.0 * b * best))) continue;
        t = Cq <= 0.0 ? 0.0 : Cq / (std::sqrt(disc) - b);
      } else {
        const double sig = sig0 * s_now;
        const double Cq = dx * dx + dy * dy - sig * sig;
        const double grow = sig0 * rate;  // d(sigma s)/dt
        const double B = b - sig * grow;
        const double A = dvx * dvx + dvy * dvy - grow * grow;
        if (Cq <= 0.0) {
          if (B >= 0.0) continue;
          t = 0.0;
        } else {
          if (B >= 0.0 && A >= 0.0) continue;
          const double disc = B * B - A * Cq;
          if (disc < 0.0) continue;
          t = Cq / (-B + std::sqrt(disc));
        }
      }
      const bool earlier = t < best;
      best = earlier ? t : best;
      partner = earlier ? j : partner;
    }
    if (partner >= 0) type = kCollision;
  }

  // scan_pairs<false> in two passes (fixed diameters): the first tests every
  // candidate without a branch and keeps the hits (approaching, real root,
  // possibly before the starting `best`); the second computes their times,
  // independent square roots that pipeline. One loop exit to mispredict instead
  // of a coin flip per candidate; more hits when no early bath kick bounds
  // `best`. The same test and formula as scan_pairs: the same result bit for bit.
  void scan_pairs_compacting(std::int32_t i, double xi, double yi, double& best, std::uint8_t& type,
                             std::int32_t& partner) const {
    const Hot& p = H[i];
    const double s_now = scale_at(now);
    const double* sig_row = sigma[p.species];
    int n;
    const std::uint32_t* list = prefetched_list(i, n);
    double* hit_c = hit_buffer.data();
    double* hit_b = hit_c + list_stride;
    double* hit_disc = hit_b + list_stride;
    std::int32_t* hit_j = hit_index.data();
    int hits = 0;
    const double best0 = best;
    for (int k = 0; k < n; ++k) {
      const auto [dx, dy, dvx, dvy, j, species] = relative(list[k], xi, yi, p.vx, p.vy);
      const double b = dx * dvx + dy * dvy;
      const double sig = sig_row[species] * s_now;
      const double Cq = dx * dx + dy * dy - sig * sig;
      const double v2 = dvx * dvx + dvy * dvy;
      const double disc = b * b - v2 * Cq;
      hit_c[hits] = Cq;
      hit_b[hits] = b;
      hit_disc[hits] = disc;
      hit_j[hits] = j;
      hits += static_cast<int>((b < 0.0) & (disc > 0.0) & (Cq < -2.0 * b * best0));
    }
    for (int h = 0; h < hits; ++h) {
      const double t = hit_c[h] <= 0.0 ? 0.0 : hit_c[h] / (std::sqrt(hit_disc[h]) - hit_b[h]);
      // scan_pairs' own test with the current best, so both accept the same hits
      // even where rounding could split "t < best" from "C < -2 b best".
      const bool earlier = (hit_c[h] < -2.0 * hit_b[h] * best) & (t < best);
      best = earlier ? t : best;
      partner = earlier ? hit_j[h] : partner;
    }
    if (partner >= 0) type = kCollision;
  }

  bool compacting_scan() const {
    return pair_scan == Simulation::PairScan::compacting ||
           (pair_scan == Simulation::PairScan::automatic && model.gamma <= 0.0);
  }

  void predict(std::int32_t i) {
    const Hot& p = H[i];
    Cold& pc = C[i];
    const double dti = now - p.t;
    const double xi = p.x + p.vx * dti, yi = p.y + p.vy * dti;
    double best = kInf;
    std::uint8_t type = kNoEvent;
    std::int32_t partner = -1;
    const double kick_time = kick_time_of(pc);
    if (kick_time - now < best) {
      best = kick_time - now;
      type = kKick;
    }
    if (rate != 0.0) scan_pairs<true>(i, xi, yi, best, type, partner);
    else if (compacting_scan()) scan_pairs_compacting(i, xi, yi, best, type, partner);
    else scan_pairs<false>(i, xi, yi, best, type, partner);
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
        if (exit < best || type == kNoEvent) {
          best = exit;
          type = kListUpdate;
          partner = -1;
        }
      }
    }
    pc.event_type = type;
    pc.partner = partner;
    pc.partner_counter = partner >= 0 ? H[partner].counter : 0;
    pc.event_time = type == kKick ? kick_time : now + best;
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
      by_id[C[i].id] = 0.5 * (p.vx * p.vx + p.vy * p.vy) / inv_mass[p.species];
      species[C[i].id] = p.species;
    }
    kinetic[0] = kinetic[1] = 0.0;
    for (size_t k = 0; k < size(); ++k) kinetic[species[k]] += by_id[k];
  }

  // ---- event handlers ----
  void collide(std::int32_t i, std::int32_t j) {
    Hot& p = H[i];
    Hot& q = H[j];
    advance(p);
    advance(q);
    double dx = q.x - p.x, dy = q.y - p.y;
    if (dx > 0.5 * Lx) dx -= Lx; else if (dx < -0.5 * Lx) dx += Lx;
    if (dy > 0.5 * Ly) dy -= Ly; else if (dy < -0.5 * Ly) dy += Ly;
    const double r = std::sqrt(dx * dx + dy * dy);
    const double nx = dx / r, ny = dy / r;  // from i to j
    const double un = (q.vx - p.vx) * nx + (q.vy - p.vy) * ny;  // < 0 when approaching
    const int a = p.species, b = q.species;
    const double mred = reduced_mass[a][b];
    double impulse;  // J: v_i -= J/m_i n, v_j += J/m_j n
    if (rate == 0.0) {
      if (un >= 0.0) {
        // Prediction and this test disagree at round-off (a t = 0 event of a pair that
        // is not approaching): no impulse, but bump the counters so that neither
        // particle re-predicts the same t = 0 event forever.
        ++H[i].counter;
        ++H[j].counter;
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
        ++H[i].counter;  // as above: no impulse, no endless t = 0 re-prediction
        ++H[j].counter;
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
    ++H[i].counter;
    ++H[j].counter;
    const int pair = pair_index(a, b);
    ++stats.collisions[pair];
    stats.virial[pair] += r * impulse;
  }

  void kick(std::int32_t i) {
    Hot& p = H[i];
    Cold& c = C[i];
    advance(p);
    detail::CounterNormals normal(seed, detail::Stream::bath_kick, c.id, c.kick_index);
    const double n1 = normal.next(), n2 = normal.next();
    const double sd = kick_sd[p.species];
    const double v2 = p.vx * p.vx + p.vy * p.vy;
    p.vx = p.vx * decay + sd * n1;  // exact Ornstein-Uhlenbeck update (docs/sampler.md Eq. S1)
    p.vy = p.vy * decay + sd * n2;
    integrate_kinetic();
    kinetic[p.species] += 0.5 * (p.vx * p.vx + p.vy * p.vy - v2) / inv_mass[p.species];
    ++p.counter;
    ++c.kick_index;
    ++stats.kicks;
  }

  // The speed scale of the run, sqrt(T / m_L) with T the larger of T_b and the kinetic
  // temperature: rates are judged in units of sigma_L / that speed, so the runaway test
  // means the same at any T_b (velocities are in raw units of sqrt(T_b / m)).
  double thermal_speed() const {
    double twice_kinetic = 0.0;
    for (const Hot& p : H) twice_kinetic += (p.vx * p.vx + p.vy * p.vy) / inv_mass[p.species];
    const double T = std::max(model.bath_temperature, 0.5 * twice_kinetic / static_cast<double>(size()));
    return std::sqrt(T * inv_mass[1]);
  }

  // The largest speed a configuration handed to the engine may hold (docs/sampler.md §7).
  double speed_bound(int species) const { return 1e6 * std::sqrt(model.bath_temperature / model.mass(species)); }

  void check_rate() {
    const double elapsed = now - time_at_check;
    const std::uint64_t collisions = stats.total_collisions() - collisions_at_check;
    const double limit = rate_limit * thermal_speed() / sigma[1][1] * static_cast<double>(size()) * elapsed;
    if (static_cast<double>(collisions) > limit && collisions > 100 * size()) {
      std::ostringstream m;
      m << "collision rate runaway at t = " << now << ": " << collisions << " collisions in " << elapsed
        << " time units for " << size() << " particles (limit " << rate_limit
        << " per particle per sigma_L / sqrt(T / m_L)). "
        << (rate != 0.0 ? "The growing disks jammed: the target area fraction is not reachable from this start."
                        : "Inelastic collapse: raise --elastic-threshold or alpha.");
      throw SimulationError(m.str());
    }
    events_since_check = 0;
    collisions_at_check = stats.total_collisions();
    time_at_check = now;
  }

  // Relabels particles in cell order (see events_since_renumber). Trajectory-neutral.
  // Particle k's records become those of particle order[k] (indices inside them are the caller's).
  void permute_records(const std::vector<std::int32_t>& order) {
    std::vector<Hot> H2(order.size());
    AlignedVector<Cold> C2(order.size());
    for (size_t k = 0; k < order.size(); ++k) H2[k] = H[order[k]], C2[k] = C[order[k]];
    H.swap(H2);
    C.swap(C2);
  }

  void renumber() {
    const std::int32_t n = static_cast<std::int32_t>(size());
    std::vector<std::int32_t> order;  // new -> old
    order.reserve(n);
    for (size_t c = 0; c < count.size(); ++c)
      for (int k = 0; k < count[c]; ++k) order.push_back(members[c * capacity + k].index);
    std::vector<std::int32_t> new_index(n);
    for (std::int32_t k = 0; k < n; ++k) new_index[order[k]] = k;
    for (std::int32_t k = 0; k < n; ++k)
      if (C[k].partner >= 0) C[k].partner = new_index[C[k].partner];
    for (size_t c = 0; c < count.size(); ++c)
      for (int k = 0; k < count[c]; ++k) members[c * capacity + k].index = new_index[members[c * capacity + k].index];
    AlignedVector<std::uint32_t> lists2(neighbours.size());
    for (std::int32_t k = 0; k < n; ++k) {
      const std::uint32_t* old_list = list_of(order[k]);
      lists2[static_cast<size_t>(k) * list_stride] = old_list[0];
      for (std::uint32_t m = 1; m <= old_list[0]; ++m) {
        const std::uint32_t entry = old_list[m];
        lists2[static_cast<size_t>(k) * list_stride + m] =
            list_entry(new_index[entry_particle(entry)], static_cast<int>(entry & kImageMask));
      }
    }
    neighbours.swap(lists2);
    permute_records(order);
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
    while (true) {
      if (next_event_time() > t_stop) break;
      const std::int32_t i = next_event_particle();
      // Memory latency, not arithmetic, bounds this loop once N outgrows the
      // cache: start the loads this event and the likely next ones will need.
      __builtin_prefetch(&H[i]);
      __builtin_prefetch(list_of(i));
      for (std::size_t k = 1; k <= 2; ++k)
        if (const std::int32_t u = calendar.upcoming_particle(k); u >= 0) __builtin_prefetch(&C[u]);
      Cold& pc = C[i];
      now = pc.event_time;
      switch (pc.event_type) {
        case kCollision: {
          const std::int32_t j = pc.partner;
          __builtin_prefetch(list_of(j));
          __builtin_prefetch(&C[j], 1);
          calendar.prefetch(i);
          calendar.prefetch(j);
          if (H[j].counter != pc.partner_counter) {  // stale: the partner moved differently since
            ++stats.stale_events;
            predict(i);
            queue_update(i);
            break;
          }
          collide(i, j);
          predict(i);
          queue_update(i);
          predict(j);
          queue_update(j);
          break;
        }
        case kListUpdate:
          update_list(i);
          predict(i);
          queue_update(i);
          break;
        case kKick:
          kick(i);
          predict(i);
          queue_update(i);
          break;
        default:
          predict(i);
          queue_update(i);
      }
      if (++events_since_check >= (1u << 20)) {
        check_rate();
        if (interrupt && interrupt->load()) {
          interrupted = true;  // stop at this event's time; the caller decides what to do
          integrate_kinetic();
          return;
        }
      }
      if (++events_since_renumber >= renumber_every()) renumber();
    }
    now = t_stop;
    integrate_kinetic();
    if (events_since_check > 0 && now > time_at_check) check_rate();
  }

  // Everything at `now`: list centres at the positions, cells and lists built
  // anew, every event predicted, the queue rebuilt. Depends only on the particle
  // order and state, so a resumed run rebuilds exactly what the original did.
  void rebuild() {
    const auto n = static_cast<std::int32_t>(size());
    prefetch_neighbours = size() * sizeof(Hot) > (std::size_t{256} << 10);
    std::vector<std::int32_t> cell(n), first(count.size() + 1, 0);
    for (std::int32_t i = 0; i < n; ++i) {
      Hot& p = H[i];
      advance(p);
      p.x = wrap(p.x, Lx);
      p.y = wrap(p.y, Ly);
      cell[i] = cell_of(p.x, p.y);
      ++first[cell[i] + 1];
    }
    // Particles in cell order (a stable counting sort): neighbours near in memory
    // from the start, not only after the first renumbering.
    for (size_t c = 0; c < count.size(); ++c) first[c + 1] += first[c];
    std::vector<std::int32_t> order(n);
    for (std::int32_t i = 0; i < n; ++i) order[first[cell[i]]++] = i;
    permute_records(order);
    std::fill(count.begin(), count.end(), 0);
    for (std::int32_t i = 0; i < n; ++i) {
      const Hot& p = H[i];
      C[i].centre_x = p.x;
      C[i].centre_y = p.y;
      cell_insert(i, cell_of(p.x, p.y));
    }
    events_since_renumber = 0;
    neighbours.assign(size() * list_stride, 0);
    size_scratch();
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(size()); ++i) collect_neighbours(i, true);
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(size()); ++i) predict(i);
    queue_build();
    integrate_kinetic();  // with the energies of the interval that ends here
    recompute_kinetic();
    events_since_check = 0;
    collisions_at_check = stats.total_collisions();
    time_at_check = now;
  }

  void positions_now(std::vector<double>& x, std::vector<double>& y) const {
    x.resize(size());
    y.resize(size());
    for (size_t i = 0; i < size(); ++i) {
      const Hot& p = H[i];
      x[i] = wrap(p.x + p.vx * (now - p.t), Lx);
      y[i] = wrap(p.y + p.vy * (now - p.t), Ly);
    }
  }
};

Simulation::Simulation(std::unique_ptr<Engine> engine) : engine_(std::move(engine)) {}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

Simulation::Simulation(const ModelParameters& model, const Configuration& initial, std::uint64_t seed,
                       double diameter_scale)
    : engine_(std::make_unique<Engine>()) {
  model.validate();
  if (!(diameter_scale > 0.0 && diameter_scale <= 1.0))
    throw ParameterError("diameter-scale", diameter_scale, "(0, 1]");
  Engine& e = *engine_;
  e.model = model;
  e.seed = seed;
  const size_t n = initial.size();
  if (n < 2) throw ParameterError("N", static_cast<double>(n), "[2, inf)");
  if (n >= static_cast<size_t>(kMaxParticles))
    throw ParameterError("N", static_cast<double>(n), "[2, 2^28)");
  if (initial.x.size() != n || initial.y.size() != n || initial.vx.size() != n || initial.vy.size() != n)
    throw ParameterError("configuration", "inconsistent array sizes", "(one x, y, vx, vy per particle)");
  // Normal, not merely positive: a subnormal box length overflows every position / L.
  if (!(initial.Lx > 0 && initial.Ly > 0 && std::isnormal(initial.Lx) && std::isnormal(initial.Ly)))
    throw ParameterError("box", format_number(initial.Lx) + " x " + format_number(initial.Ly),
                         "(0, inf)^2, finite and not subnormal");
  e.Lx = initial.Lx;
  e.Ly = initial.Ly;
  e.now = initial.time;
  e.kinetic_time = initial.time;
  e.t_ref = initial.time;
  e.scale_ref = diameter_scale;
  e.set_constants();
  e.H.resize(n);
  e.C.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Hot& p = e.H[i];
    Cold& pc = e.C[i];
    p = Hot{};
    pc = Cold{};
    if (initial.species[i] > 1) throw ParameterError("species", initial.species[i], "{0 (S), 1 (L)}");
    for (double v : {initial.x[i], initial.y[i], initial.vx[i], initial.vy[i]})
      if (!std::isfinite(v)) throw ParameterError("configuration", "non-finite position or velocity", "(finite)");
    if (const double bound = e.speed_bound(initial.species[i]);
        !(std::hypot(initial.vx[i], initial.vy[i]) <= bound))
      throw ParameterError("configuration",
                           "speed " + format_number(std::hypot(initial.vx[i], initial.vy[i])) + " of particle " +
                               std::to_string(i),
                           "[0, " + format_number(bound) +
                               "]: |v| <= 1e6 sqrt(T_b / m_i), a kinetic energy at most 1e12 T_b (a faster disk "
                               "would cross the box ~1e6 times per thermal time)");
    p.x = initial.x[i];
    p.y = initial.y[i];
    p.vx = initial.vx[i];
    p.vy = initial.vy[i];
    p.t = e.now;
    p.species = initial.species[i];
    pc.id = static_cast<std::uint32_t>(i);
    e.first_kick_index(pc);
  }
  e.set_cells();
  e.rebuild();
  // Overlaps in a configuration handed to us are bad input (exit 2), not a failure of the run.
  try {
    check_no_overlaps();
  } catch (const SimulationError& overlap) {
    throw InputError(std::string("the initial configuration has overlapping disks: ") + overlap.what());
  }
}

void Simulation::run_until(double t) { engine_->run_until(t); }
void Simulation::set_interrupt_flag(const std::atomic<bool>* flag) { engine_->interrupt = flag; }
bool Simulation::interrupted() const { return engine_->interrupted; }
double Simulation::time() const { return engine_->now; }
std::uint64_t Simulation::seed() const { return engine_->seed; }
const ModelParameters& Simulation::model() const { return engine_->model; }
std::size_t Simulation::size() const { return engine_->size(); }
const CollisionStatistics& Simulation::statistics() const { return engine_->stats; }
void Simulation::reset_statistics() {
  engine_->stats = CollisionStatistics{};
  engine_->collisions_at_check = 0;
}
void Simulation::resynchronize() { engine_->rebuild(); }
double Simulation::diameter_scale() const { return engine_->scale_at(engine_->now); }
double Simulation::thermal_speed() const { return engine_->thermal_speed(); }
std::size_t Simulation::memory_bytes() const {
  const Engine& e = *engine_;
  return e.H.capacity() * sizeof(Hot) + e.C.capacity() * sizeof(Cold) + e.calendar.memory_bytes() +
         e.members.capacity() * sizeof(CellEntry) + e.count.capacity() * sizeof(std::int32_t) +
         e.neighbours.capacity() * sizeof(std::uint32_t) +
         e.stencil.capacity() * (sizeof(e.stencil[0]) + sizeof(e.stencil_image[0]));
}

double Simulation::mean_list_length() const {
  double total = 0;
  for (std::size_t i = 0; i < engine_->size(); ++i) total += engine_->neighbours[i * engine_->list_stride];
  return total / static_cast<double>(engine_->size());
}
double Simulation::list_shell() const { return engine_->shell / engine_->model.max_contact_distance(); }
void Simulation::set_synchronous_kicks(bool on) {
  Engine& e = *engine_;
  e.synchronous_kicks = on;
  for (auto& c : e.C) e.first_kick_index(c);
  e.rebuild();
}
void Simulation::set_pair_scan(PairScan scan) { engine_->pair_scan = scan; }
void Simulation::set_list_shell(double half_width) {
  if (!(half_width > 0.0 && half_width <= 2.0)) throw ParameterError("list-shell", half_width, "(0, 2]");
  Engine& e = *engine_;
  e.shell_request = half_width;
  e.set_cells();
  e.rebuild();
}

void Simulation::set_collision_rate_limit(double limit) {
  if (!(limit > 0)) throw ParameterError("collision-rate-limit", limit, "(0, inf)");
  engine_->rate_limit = limit;
}

Configuration Simulation::configuration() const {
  const Engine& e = *engine_;
  Configuration c;
  c.Lx = e.Lx;
  c.Ly = e.Ly;
  c.time = e.now;
  e.positions_now(c.x, c.y);
  // Returned in the order of the permanent ids (the engine renumbers internally).
  const size_t n = e.size();
  c.species.resize(n);
  c.vx.resize(n);
  c.vy.resize(n);
  std::vector<double> x(n), y(n);
  for (size_t i = 0; i < n; ++i) {
    const std::uint32_t id = e.C[i].id;
    c.species[id] = e.H[i].species;
    c.vx[id] = e.H[i].vx;
    c.vy[id] = e.H[i].vy;
    x[id] = c.x[i];
    y[id] = c.y[i];
  }
  c.x.swap(x);
  c.y.swap(y);
  return c;
}

void Simulation::check_no_overlaps(double tolerance) const {
  const Engine& e = *engine_;
  std::vector<double> x, y;
  e.positions_now(x, y);
  std::vector<std::int32_t> head(e.count.size(), -1), next(e.size(), -1);
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(e.size()); ++i) {
    const int c = e.cell_of(x[i], y[i]);
    next[i] = head[c];
    head[c] = i;
  }
  const double s = e.scale_at(e.now);
  for (size_t c = 0; c < head.size(); ++c)
    for (std::int32_t i = head[c]; i >= 0; i = next[i])
      for (int k = 0; k < 9; ++k)
        for (std::int32_t j = head[e.stencil[c][k]]; j >= 0; j = next[j]) {
          if (j <= i) continue;
          double dx = x[j] - x[i], dy = y[j] - y[i];
          dx -= e.Lx * std::nearbyint(dx / e.Lx);
          dy -= e.Ly * std::nearbyint(dy / e.Ly);
          const double r = std::sqrt(dx * dx + dy * dy);
          const double sig = e.sigma[e.H[i].species][e.H[j].species] * s;
          if (r < sig * (1.0 - tolerance)) {
            std::ostringstream m;
            m.precision(17);
            m << "overlap at t = " << e.now << ": particles " << e.C[i].id << " and " << e.C[j].id << " at distance "
              << r << " < contact distance " << sig << " (relative overlap " << 1.0 - r / sig << ")";
            throw SimulationError(m.str());
          }
        }
}

void Simulation::set_diameter_scale(double scale, double rate) {
  if (!(scale > 0.0 && scale <= 1.0)) throw ParameterError("diameter-scale", scale, "(0, 1]");
  if (!std::isfinite(rate)) throw ParameterError("growth-rate", rate, "(finite)");
  Engine& e = *engine_;
  e.scale_ref = scale;
  e.rate = rate;
  e.t_ref = e.now;
  e.rebuild();
}

void Simulation::scale_velocities(double factor) {
  if (!(factor > 0.0 && std::isfinite(factor))) throw ParameterError("velocity-scale", factor, "(0, inf)");
  Engine& e = *engine_;
  for (size_t i = 0; i < e.size(); ++i) {
    e.advance(e.H[i]);
    e.H[i].vx *= factor;
    e.H[i].vy *= factor;
    ++e.H[i].counter;
  }
  e.rebuild();
}

std::string Simulation::state() const {
  const Engine& e = *engine_;
  detail::BinaryWriter w;
  w.put_string(kStateMagic);
  w.put(e.model.size_ratio);
  w.put<std::uint8_t>(e.model.mass_ratio.has_value());
  w.put(e.model.mass_ratio.value_or(0.0));
  w.put<std::uint8_t>(e.model.sigma_LS.has_value());
  w.put(e.model.sigma_LS.value_or(0.0));
  w.put<std::uint8_t>(e.model.additive);
  w.put(e.model.alpha);
  w.put(e.model.gamma);
  w.put(e.model.bath_temperature);
  w.put(e.model.bath_interval);
  w.put(e.model.elastic_threshold);
  w.put(e.model.delta);
  w.put(e.seed);
  w.put(e.Lx);
  w.put(e.Ly);
  w.put(e.now);
  w.put(e.scale_ref);
  w.put(e.rate);
  w.put(e.t_ref);
  w.put(e.stats);
  w.put(e.rate_limit);
  w.put(e.events_since_renumber);
  w.put<std::uint64_t>(e.size());
  for (size_t i = 0; i < e.size(); ++i) {  // in the engine's current (cell) order
    const Hot& p = e.H[i];
    // Positions advanced to `now` (exact when saved right after resynchronize()).
    const double dt = e.now - p.t;
    w.put(p.x + p.vx * dt);
    w.put(p.y + p.vy * dt);
    w.put(p.vx);
    w.put(p.vy);
    w.put(e.C[i].kick_index);
    w.put(e.C[i].id);
    w.put(p.counter);
    w.put(p.species);
  }
  w.put(detail::fnv1a(w.buffer()));
  return std::move(w.buffer());
}

Simulation Simulation::from_state(std::string_view state) {
  if (state.size() < sizeof(std::uint64_t)) throw SimulationError("state: too short");
  const std::string_view body = state.substr(0, state.size() - sizeof(std::uint64_t));
  std::uint64_t stored;
  std::memcpy(&stored, state.data() + body.size(), sizeof stored);
  if (stored != detail::fnv1a(body)) throw SimulationError("state: checksum mismatch (corrupted or truncated checkpoint)");
  detail::BinaryReader r(body);
  if (r.get_string() != kStateMagic) throw SimulationError("state: not a granmix simulation state (or another version)");
  auto e = std::make_unique<Engine>();
  e->model.size_ratio = r.get<double>();
  if (r.get<std::uint8_t>()) e->model.mass_ratio = r.get<double>(); else r.get<double>();
  if (r.get<std::uint8_t>()) e->model.sigma_LS = r.get<double>(); else r.get<double>();
  e->model.additive = r.get<std::uint8_t>();
  e->model.alpha = r.get<std::array<double, 3>>();
  e->model.gamma = r.get<double>();
  e->model.bath_temperature = r.get<double>();
  e->model.bath_interval = r.get<double>();
  e->model.elastic_threshold = r.get<double>();
  e->model.delta = r.get<double>();
  e->model.validate();
  e->seed = r.get<std::uint64_t>();
  e->Lx = r.get<double>();
  e->Ly = r.get<double>();
  e->now = r.get<double>();
  e->scale_ref = r.get<double>();
  e->rate = r.get<double>();
  e->t_ref = r.get<double>();
  e->stats = r.get<CollisionStatistics>();
  e->rate_limit = r.get<double>();
  e->events_since_renumber = r.get<std::uint64_t>();
  const auto n = r.get<std::uint64_t>();
  if (n > body.size()) throw SimulationError("state: implausible particle count");
  // A checksum detects corruption, not a state that was valid when written by another build
  // or crafted: every restored number is checked before the engine trusts it.
  auto bad = [](const std::string& field, const std::string& why) {
    throw SimulationError("state: " + field + " " + why + " (not a state this engine wrote)");
  };
  if (n < 2 || n >= static_cast<std::uint64_t>(kMaxParticles)) bad("N = " + std::to_string(n), "outside [2, 2^28)");
  if (!(std::isfinite(e->Lx) && std::isfinite(e->Ly) && e->Lx > 0 && e->Ly > 0))
    bad("box " + format_number(e->Lx) + " x " + format_number(e->Ly), "is not finite and positive");
  // More than ~1e8 area per disk would ask the cell grid for absurd memory.
  if (e->Lx * e->Ly > 1e8 * static_cast<double>(n)) bad("box", "is implausibly large for N disks");
  for (auto [name, v] : {std::pair<const char*, double>{"time", e->now}, {"t_ref", e->t_ref}, {"rate", e->rate},
                         {"rate_limit", e->rate_limit}})
    if (!std::isfinite(v)) bad(name, "is not finite");
  for (double v : e->stats.kinetic_time_integral)
    if (!(std::isfinite(v) && v >= 0)) bad("kinetic-energy time integral", "is not finite and >= 0");
  e->kinetic_time = e->now;
  if (!(e->scale_ref > 0 && e->scale_ref <= 1)) bad("diameter scale " + format_number(e->scale_ref), "outside (0, 1]");
  e->set_constants();
  e->H.resize(n);
  e->C.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Hot& p = e->H[i];
    Cold& c = e->C[i];
    p = Hot{};
    c = Cold{};
    p.x = r.get<double>();
    p.y = r.get<double>();
    p.vx = r.get<double>();
    p.vy = r.get<double>();
    c.kick_index = r.get<std::uint64_t>();
    c.id = r.get<std::uint32_t>();
    c.kick_phase = e->phase(c.id);  // the kick index is restored as saved
    p.counter = r.get<std::uint32_t>();
    p.species = r.get<std::uint8_t>();
    p.t = e->now;
    const std::string who = "particle " + std::to_string(i);
    if (p.species > 1) bad(who, "has species " + std::to_string(p.species));
    if (!(std::isfinite(p.vx) && std::isfinite(p.vy) && std::hypot(p.vx, p.vy) <= e->speed_bound(p.species)))
      bad(who, "has a non-finite velocity or one above 1e6 sqrt(T_b / m)");
    if (!(p.x >= 0 && p.x < e->Lx && p.y >= 0 && p.y < e->Ly)) bad(who, "is outside the box");
    if (c.id >= n) bad(who, "has id " + std::to_string(c.id) + " >= N");
  }
  if (r.position() != body.size()) throw SimulationError("state: trailing data");
  {
    std::vector<bool> seen(n, false);
    for (const Cold& c : e->C) {
      if (seen[c.id]) bad("id " + std::to_string(c.id), "appears twice");
      seen[c.id] = true;
    }
  }
  e->set_cells();
  e->rebuild();
  Simulation restored(std::move(e));
  restored.check_no_overlaps();  // throws SimulationError naming the pair
  return restored;
}

}  // namespace granmix::sim
