// The EDMD engine (docs/sampler.md §2-4): one predicted event per particle
// (collision, cell crossing or bath kick) kept in an indexed binary heap, lazy
// invalidation through per-particle collision counters, cell lists sized by the
// largest contact distance, lazy positions (each particle has its own time).
#include "granmix/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "binary_io.hpp"
#include "random.hpp"

namespace granmix::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
enum EventType : std::uint8_t { kNoEvent = 0, kCollision = 1, kCrossing = 2, kKick = 3 };
constexpr char kStateMagic[] = "granmix-sim-state-v1";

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
  std::uint8_t species;
  std::uint8_t pad[7];
};
static_assert(sizeof(Hot) == 48);

// Everything else.
struct Cold {
  double event_time;
  double kick_time;  // next bath kick (absolute), inf without bath
  std::uint64_t kick_index;
  std::uint32_t id;
  std::uint32_t counter;  // bumped when the velocity changes: invalidates partners' events
  std::int32_t partner;
  std::uint32_t partner_counter;
  std::int32_t cell;
  std::int32_t slot;  // index within the cell's member array
  std::uint8_t event_type;
  std::uint8_t crossing;  // 0 +x, 1 -x, 2 +y, 3 -y
};

struct HeapEntry {
  double time;
  std::int32_t index;
};

}  // namespace

struct Simulation::Engine {
  ModelParameters model;
  std::uint64_t seed = 0;
  double Lx = 0, Ly = 0;
  double now = 0;
  // diameter scale s(t) = scale_ref + rate (t - t_ref)
  double scale_ref = 1.0, rate = 0.0, t_ref = 0.0;
  std::vector<Hot> H;
  std::vector<Cold> C;
  std::vector<HeapEntry> heap;
  std::vector<std::int32_t> heap_pos;  // position of each particle in `heap` (compact: hot in cache)
  // cells
  int ncx = 0, ncy = 0;
  double wx = 0, wy = 0;
  // Members of cell c: members[c * capacity .. + count[c]) (contiguous: no pointer chasing).
  std::vector<std::int32_t> members;
  std::vector<std::int32_t> count;
  int capacity = 8;
  std::vector<std::array<std::int32_t, 9>> neighbours;
  // Periodic image shift to add to a neighbour's position, per (cell, stencil slot):
  // removes the minimum-image branches from the pair loop.
  std::vector<std::array<std::array<double, 2>, 9>> shifts;
  // pair constants, indexed [a][b]
  double sigma[2][2]{}, alpha[2][2]{}, reduced_mass[2][2]{}, inv_mass[2]{};
  double decay = 1.0, kick_sd[2]{}, guard_velocity = 0.0;
  CollisionStatistics stats;
  double rate_limit = 1e6;
  std::uint64_t events_since_check = 0, collisions_at_check = 0;
  double time_at_check = 0.0;
  // Renumbering particles in cell order keeps neighbours close in memory. It is a
  // pure relabelling (events, partners and the heap are remapped, nothing is
  // re-predicted), done every `renumber_every` events: deterministic, and saved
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
    const double w = model.max_contact_distance() * 1.0001;
    ncx = static_cast<int>(std::floor(Lx / w));
    ncy = static_cast<int>(std::floor(Ly / w));
    if (ncx < 3 || ncy < 3) {
      std::ostringstream m;
      m << "box " << Lx << " x " << Ly << " is too small for cell lists (needs at least 3 x 3 cells of "
        << w << "); use more particles";
      throw InvalidParameter("N", static_cast<double>(size()), "(larger: " + m.str() + ")");
    }
    wx = Lx / ncx;
    wy = Ly / ncy;
    const size_t cells = static_cast<size_t>(ncx) * ncy;
    count.assign(cells, 0);
    members.assign(cells * capacity, -1);
    neighbours.assign(cells, {});
    shifts.assign(cells, {});
    for (int cy = 0; cy < ncy; ++cy)
      for (int cx = 0; cx < ncx; ++cx) {
        const int c = cy * ncx + cx;
        int k = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx, ++k) {
            neighbours[c][k] = ((cy + dy + ncy) % ncy) * ncx + (cx + dx + ncx) % ncx;
            shifts[c][k] = {cx + dx < 0 ? -Lx : cx + dx >= ncx ? Lx : 0.0,
                            cy + dy < 0 ? -Ly : cy + dy >= ncy ? Ly : 0.0};
          }
      }
  }

  double phase(std::uint32_t id) const {
    return 1.0 - detail::uniform01(detail::philox(seed, detail::Stream::bath_phase, id, 0).v[0]);  // [0, 1)
  }
  double kick_time_of(const Cold& c) const {
    return model.gamma > 0.0 ? (static_cast<double>(c.kick_index) + phase(c.id)) * model.bath_interval : kInf;
  }
  void first_kick_index(Cold& c) const {
    if (model.gamma <= 0.0) return;
    const double ph = phase(c.id);
    double k = std::floor(now / model.bath_interval - ph) + 1.0;
    if (k < 0) k = 0;
    c.kick_index = static_cast<std::uint64_t>(k);
    while ((static_cast<double>(c.kick_index) + ph) * model.bath_interval <= now) ++c.kick_index;
  }

  double scale_at(double t) const { return scale_ref + rate * (t - t_ref); }

  // ---- heap of (event time, particle), min first; ties by index ----
  static bool earlier(const HeapEntry& a, const HeapEntry& b) {
    return a.time < b.time || (a.time == b.time && a.index < b.index);
  }
  void sift_up(int i) {
    const HeapEntry e = heap[i];
    while (i > 0) {
      const int parent = (i - 1) >> 1;
      if (!earlier(e, heap[parent])) break;
      heap[i] = heap[parent];
      heap_pos[heap[i].index] = i;
      i = parent;
    }
    heap[i] = e;
    heap_pos[e.index] = i;
  }
  void sift_down(int i) {
    const int n = static_cast<int>(heap.size());
    const HeapEntry e = heap[i];
    while (true) {
      const int l = 2 * i + 1;
      if (l >= n) break;
      int m = l;
      if (l + 1 < n && earlier(heap[l + 1], heap[l])) m = l + 1;
      if (!earlier(heap[m], e)) break;
      heap[i] = heap[m];
      heap_pos[heap[i].index] = i;
      i = m;
    }
    heap[i] = e;
    heap_pos[e.index] = i;
  }
  void heap_update(std::int32_t i) {
    const int pos = heap_pos[i];
    const double old_time = heap[pos].time;
    heap[pos].time = C[i].event_time;
    if (C[i].event_time < old_time) sift_up(pos);
    else sift_down(pos);
  }

  // ---- cells ----
  void grow_cells() {  // a cell is full: double every cell's capacity (rare, O(N))
    const int old_capacity = capacity;
    capacity *= 2;
    std::vector<std::int32_t> bigger(count.size() * capacity, -1);
    for (size_t c = 0; c < count.size(); ++c)
      for (int k = 0; k < count[c]; ++k) bigger[c * capacity + k] = members[c * old_capacity + k];
    members.swap(bigger);
  }
  void cell_insert(std::int32_t i, std::int32_t c) {
    if (count[c] == capacity) grow_cells();
    C[i].cell = c;
    C[i].slot = count[c];
    members[static_cast<size_t>(c) * capacity + count[c]++] = i;
  }
  void cell_remove(std::int32_t i) {
    const std::int32_t c = C[i].cell;
    const std::int32_t last = members[static_cast<size_t>(c) * capacity + --count[c]];
    members[static_cast<size_t>(c) * capacity + C[i].slot] = last;
    C[last].slot = C[i].slot;
  }
  int cell_of(double x, double y) const {
    int cx = static_cast<int>(x / wx), cy = static_cast<int>(y / wy);
    cx = std::clamp(cx, 0, ncx - 1);
    cy = std::clamp(cy, 0, ncy - 1);
    return cy * ncx + cx;
  }

  void advance(Hot& p) const {
    const double dt = now - p.t;
    p.x += p.vx * dt;
    p.y += p.vy * dt;
    p.t = now;
  }

  // ---- prediction ----
  // Earliest collision of i (at xi, yi now) with the particles of its 3 x 3 cells,
  // if earlier than `best`. Positions in a cell are within round-off of its bounds,
  // so the stencil's image shift replaces the minimum-image convention.
  template <bool kGrowing>
  void scan_pairs(std::int32_t i, double xi, double yi, double& best, std::uint8_t& type, std::int32_t& partner) const {
    const Hot& p = H[i];
    const Cold& pc = C[i];
    const double s_now = scale_at(now);
    const double* sig_row = sigma[p.species];
    const auto& nb = neighbours[pc.cell];
    const auto& shift = shifts[pc.cell];
    const Hot* hot = H.data();
    const double pvx = p.vx, pvy = p.vy;
    for (int k = 0; k < 9; ++k) {
      const std::int32_t* list = members.data() + static_cast<size_t>(nb[k]) * capacity;
      const std::int32_t n_in_cell = count[nb[k]];
      const double ox = shift[k][0] - xi, oy = shift[k][1] - yi;
      for (std::int32_t m = 0; m < n_in_cell; ++m) {
        const std::int32_t j = list[m];
        const Hot& q = hot[j];
        const double dtj = now - q.t;
        const double dx = q.x + q.vx * dtj + ox, dy = q.y + q.vy * dtj + oy;
        const double dvx = q.vx - pvx, dvy = q.vy - pvy;
        const double b = dx * dvx + dy * dvy;
        const double sig0 = sig_row[q.species];
        double t;
        if constexpr (!kGrowing) {
          if (b >= 0.0 || j == i) continue;  // moving apart (or itself: b = 0)
          const double sig = sig0 * s_now;  // s_now = 1 except for a frozen shrunken start
          const double Cq = dx * dx + dy * dy - sig * sig;
          if (Cq <= 0.0) {
            t = 0.0;  // round-off overlap while approaching: collide now
          } else {
            if (Cq >= -2.0 * b * best) continue;  // t >= C / (-2b) >= best: no sqrt needed
            const double v2 = dvx * dvx + dvy * dvy;
            const double disc = b * b - v2 * Cq;
            if (disc <= 0.0) continue;
            t = Cq / (-b + std::sqrt(disc));
          }
        } else {
          if (j == i) continue;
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
        if (t < best) {
          best = t;
          type = kCollision;
          partner = j;
        }
      }
    }
  }

  void predict(std::int32_t i) {
    const Hot& p = H[i];
    Cold& pc = C[i];
    const double dti = now - p.t;
    const double xi = p.x + p.vx * dti, yi = p.y + p.vy * dti;
    // Cell crossing, relative to the logical cell's bounds.
    const int cx = pc.cell % ncx, cy = pc.cell / ncx;
    double best = kInf;
    std::uint8_t crossing = 0;
    if (p.vx > 0) best = ((cx + 1) * wx - xi) / p.vx, crossing = 0;
    else if (p.vx < 0) best = (cx * wx - xi) / p.vx, crossing = 1;
    double ty = kInf;
    if (p.vy > 0) ty = ((cy + 1) * wy - yi) / p.vy;
    else if (p.vy < 0) ty = (cy * wy - yi) / p.vy;
    if (ty < best) best = ty, crossing = p.vy > 0 ? 2 : 3;
    if (best < 0) best = 0;  // round-off just outside the logical cell: cross now
    std::uint8_t type = kCrossing;
    std::int32_t partner = -1;
    if (pc.kick_time - now < best) {
      best = pc.kick_time - now;
      type = kKick;
    }
    if (rate == 0.0) scan_pairs<false>(i, xi, yi, best, type, partner);
    else scan_pairs<true>(i, xi, yi, best, type, partner);
    pc.event_type = type;
    pc.partner = partner;
    pc.partner_counter = partner >= 0 ? C[partner].counter : 0;
    pc.crossing = crossing;
    pc.event_time = type == kKick ? pc.kick_time : now + best;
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
        ++C[i].counter;
        ++C[j].counter;
        return;
      }
      double alpha_eff = alpha[a][b];
      if (alpha_eff < 1.0 && -un < guard_velocity) {
        alpha_eff = 1.0;  // inelastic-collapse guard (docs/sampler.md §4)
        ++stats.guarded_elastic;
      }
      impulse = -(1.0 + alpha_eff) * mred * un;
    } else {
      // Growing disks: reflect the normal velocity in the frame of the growing contact.
      const double grow = sigma[a][b] * rate;
      if (un - grow >= 0.0) {
        ++C[i].counter;  // as above: no impulse, no endless t = 0 re-prediction
        ++C[j].counter;
        return;
      }
      impulse = 2.0 * mred * (grow - un);
    }
    const double ia = impulse * inv_mass[a], ib = impulse * inv_mass[b];
    p.vx -= ia * nx;
    p.vy -= ia * ny;
    q.vx += ib * nx;
    q.vy += ib * ny;
    ++C[i].counter;
    ++C[j].counter;
    const int pair = pair_index(a, b);
    ++stats.collisions[pair];
    stats.virial[pair] += r * impulse;
  }

  void cross(std::int32_t i) {
    Hot& p = H[i];
    advance(p);
    int cx = C[i].cell % ncx, cy = C[i].cell / ncx;
    switch (C[i].crossing) {
      case 0: if (++cx == ncx) cx = 0, p.x -= Lx; break;
      case 1: if (--cx < 0) cx = ncx - 1, p.x += Lx; break;
      case 2: if (++cy == ncy) cy = 0, p.y -= Ly; break;
      default: if (--cy < 0) cy = ncy - 1, p.y += Ly; break;
    }
    cell_remove(i);
    cell_insert(i, cy * ncx + cx);
    ++stats.cell_crossings;
  }

  void kick(std::int32_t i) {
    Hot& p = H[i];
    Cold& c = C[i];
    advance(p);
    const auto r = detail::philox(seed, detail::Stream::bath_kick, c.id, c.kick_index);
    double n1, n2;
    detail::two_normals(r.v[0], r.v[1], n1, n2);
    const double sd = kick_sd[p.species];
    p.vx = p.vx * decay + sd * n1;  // exact Ornstein-Uhlenbeck update (docs/sampler.md Eq. S1)
    p.vy = p.vy * decay + sd * n2;
    ++c.counter;
    ++c.kick_index;
    c.kick_time = kick_time_of(c);
    ++stats.kicks;
  }

  void check_rate() {
    const double elapsed = now - time_at_check;
    const std::uint64_t collisions = stats.total_collisions() - collisions_at_check;
    const double limit = rate_limit * static_cast<double>(size()) * elapsed;
    if (static_cast<double>(collisions) > limit && collisions > 100 * size()) {
      std::ostringstream m;
      m << "collision rate runaway at t = " << now << ": " << collisions << " collisions in " << elapsed
        << " time units for " << size() << " particles (limit " << rate_limit
        << " per particle per time unit). "
        << (rate != 0.0 ? "The growing disks jammed: the target area fraction is not reachable from this start."
                        : "Inelastic collapse: raise --elastic-threshold or alpha.");
      throw SimulationError(m.str());
    }
    events_since_check = 0;
    collisions_at_check = stats.total_collisions();
    time_at_check = now;
  }

  // Relabels particles in cell order (see events_since_renumber). Trajectory-neutral.
  void renumber() {
    const std::int32_t n = static_cast<std::int32_t>(size());
    std::vector<std::int32_t> order;  // new -> old
    order.reserve(n);
    for (size_t c = 0; c < count.size(); ++c)
      for (int k = 0; k < count[c]; ++k) order.push_back(members[c * capacity + k]);
    std::vector<std::int32_t> new_index(n);
    for (std::int32_t k = 0; k < n; ++k) new_index[order[k]] = k;
    std::vector<Hot> H2(n);
    std::vector<Cold> C2(n);
    for (std::int32_t k = 0; k < n; ++k) {
      H2[k] = H[order[k]];
      C2[k] = C[order[k]];
      if (C2[k].partner >= 0) C2[k].partner = new_index[C2[k].partner];
    }
    for (size_t c = 0; c < count.size(); ++c)
      for (int k = 0; k < count[c]; ++k) members[c * capacity + k] = new_index[members[c * capacity + k]];
    H.swap(H2);
    C.swap(C2);
    for (auto& e : heap) e.index = new_index[e.index];
    heap_pos.assign(n, 0);
    // Ties in the heap are broken by index: restore the heap property for the new labels.
    for (int k = static_cast<int>(heap.size()) / 2 - 1; k >= 0; --k) sift_down(k);
    for (int k = 0; k < static_cast<int>(heap.size()); ++k) heap_pos[heap[k].index] = k;
    events_since_renumber = 0;
  }

  void run_until(double t_stop) {
    if (!(t_stop >= now)) throw InvalidParameter("time", t_stop, "[now, inf) with now = " + std::to_string(now));
    // Cells are sized for contact distances at scale 1: growth must stop there.
    if (rate > 0.0 && scale_at(t_stop) > 1.0 + 1e-12)
      throw InvalidParameter("time", t_stop, "[now, " + std::to_string(t_ref + (1.0 - scale_ref) / rate) +
                                                "]: the growing disks would exceed their full size");
    while (!heap.empty()) {
      if (heap[0].time > t_stop) break;
      const std::int32_t i = heap[0].index;
      Cold& pc = C[i];
      now = pc.event_time;
      switch (pc.event_type) {
        case kCollision: {
          const std::int32_t j = pc.partner;
          if (C[j].counter != pc.partner_counter) {  // stale: the partner moved differently since
            predict(i);
            heap_update(i);
            break;
          }
          collide(i, j);
          predict(i);
          heap_update(i);
          predict(j);
          heap_update(j);
          break;
        }
        case kCrossing:
          cross(i);
          predict(i);
          heap_update(i);
          break;
        case kKick:
          kick(i);
          predict(i);
          heap_update(i);
          break;
        default:
          predict(i);
          heap_update(i);
      }
      if (++events_since_check >= (1u << 20)) check_rate();
      if (++events_since_renumber >= renumber_every()) renumber();
    }
    now = t_stop;
    if (events_since_check > 0 && now > time_at_check) check_rate();
  }

  // Everything at `now`, cells from positions, every event predicted, heap rebuilt.
  void rebuild() {
    std::fill(count.begin(), count.end(), 0);
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(size()); ++i) {
      Hot& p = H[i];
      advance(p);
      p.x = wrap(p.x, Lx);
      p.y = wrap(p.y, Ly);
      C[i].kick_time = kick_time_of(C[i]);
      cell_insert(i, cell_of(p.x, p.y));
    }
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(size()); ++i) predict(i);
    heap.resize(size());
    heap_pos.resize(size());
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(size()); ++i) heap[i] = {C[i].event_time, i};
    for (int k = static_cast<int>(heap.size()) / 2 - 1; k >= 0; --k) sift_down(k);
    for (int k = 0; k < static_cast<int>(heap.size()); ++k) heap_pos[heap[k].index] = k;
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
    throw InvalidParameter("diameter-scale", diameter_scale, "(0, 1]");
  Engine& e = *engine_;
  e.model = model;
  e.seed = seed;
  const size_t n = initial.size();
  if (n < 2) throw InvalidParameter("N", static_cast<double>(n), "[2, inf)");
  if (n > static_cast<size_t>(std::numeric_limits<std::int32_t>::max()))
    throw InvalidParameter("N", static_cast<double>(n), "[2, 2^31)");
  if (initial.x.size() != n || initial.y.size() != n || initial.vx.size() != n || initial.vy.size() != n)
    throw InvalidParameter("configuration", "inconsistent array sizes", "(one x, y, vx, vy per particle)");
  if (!(initial.Lx > 0 && initial.Ly > 0 && std::isfinite(initial.Lx) && std::isfinite(initial.Ly)))
    throw InvalidParameter("box", std::to_string(initial.Lx) + " x " + std::to_string(initial.Ly), "(0, inf)^2");
  e.Lx = initial.Lx;
  e.Ly = initial.Ly;
  e.now = initial.time;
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
    if (initial.species[i] > 1) throw InvalidParameter("species", initial.species[i], "{0 (S), 1 (L)}");
    for (double v : {initial.x[i], initial.y[i], initial.vx[i], initial.vy[i]})
      if (!std::isfinite(v)) throw InvalidParameter("configuration", "non-finite position or velocity", "(finite)");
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
  check_no_overlaps();
}

void Simulation::run_until(double t) { engine_->run_until(t); }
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
std::size_t Simulation::memory_bytes() const {
  const Engine& e = *engine_;
  return e.H.capacity() * sizeof(Hot) + e.C.capacity() * sizeof(Cold) + e.heap.capacity() * sizeof(HeapEntry) +
         e.heap_pos.capacity() * sizeof(std::int32_t) +
         (e.members.capacity() + e.count.capacity()) * sizeof(std::int32_t) +
         e.neighbours.capacity() * sizeof(e.neighbours[0]);
}

void Simulation::set_collision_rate_limit(double limit) {
  if (!(limit > 0)) throw InvalidParameter("collision-rate-limit", limit, "(0, inf)");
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
        for (std::int32_t j = head[e.neighbours[c][k]]; j >= 0; j = next[j]) {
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
  if (!(scale > 0.0 && scale <= 1.0)) throw InvalidParameter("diameter-scale", scale, "(0, 1]");
  if (!std::isfinite(rate)) throw InvalidParameter("growth-rate", rate, "(finite)");
  Engine& e = *engine_;
  e.scale_ref = scale;
  e.rate = rate;
  e.t_ref = e.now;
  e.rebuild();
}

void Simulation::scale_velocities(double factor) {
  if (!(factor > 0.0 && std::isfinite(factor))) throw InvalidParameter("velocity-scale", factor, "(0, inf)");
  Engine& e = *engine_;
  for (size_t i = 0; i < e.size(); ++i) {
    e.advance(e.H[i]);
    e.H[i].vx *= factor;
    e.H[i].vy *= factor;
    ++e.C[i].counter;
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
    w.put(e.C[i].counter);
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
    c.counter = r.get<std::uint32_t>();
    p.species = r.get<std::uint8_t>();
    p.t = e->now;
  }
  if (r.position() != body.size()) throw SimulationError("state: trailing data");
  e->set_cells();
  e->rebuild();
  return Simulation(std::move(e));
}

}  // namespace granmix::sim
