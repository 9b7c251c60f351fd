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

struct Particle {
  double x, y, vx, vy;  // state at the particle's own time t
  double t;
  double event_time;
  double kick_time;  // next bath kick (absolute), inf without bath
  std::uint64_t kick_index;
  std::uint32_t id;
  std::uint32_t counter;  // bumped when the velocity changes: invalidates partners' events
  std::int32_t partner;
  std::uint32_t partner_counter;
  std::int32_t cell;
  std::int32_t next, prev;  // doubly linked list of the cell
  std::int32_t heap_pos;
  std::uint8_t species;
  std::uint8_t event_type;
  std::uint8_t crossing;  // 0 +x, 1 -x, 2 +y, 3 -y
};

}  // namespace

struct Simulation::Engine {
  ModelParameters model;
  std::uint64_t seed = 0;
  double Lx = 0, Ly = 0;
  double now = 0;
  // diameter scale s(t) = scale_ref + rate (t - t_ref)
  double scale_ref = 1.0, rate = 0.0, t_ref = 0.0;
  std::vector<Particle> P;
  std::vector<std::int32_t> heap;
  // cells
  int ncx = 0, ncy = 0;
  double wx = 0, wy = 0;
  std::vector<std::int32_t> head;
  std::vector<std::array<std::int32_t, 9>> neighbours;
  std::vector<std::uint8_t> neighbour_count;
  // pair constants, indexed [a][b]
  double sigma[2][2]{}, mu[2][2]{}, alpha[2][2]{}, reduced_mass[2][2]{};
  double decay = 1.0, kick_sd[2]{}, guard_velocity = 0.0, phase_dt = 0.0;
  CollisionStatistics stats;
  double rate_limit = 1e6;
  std::uint64_t events_since_check = 0, collisions_at_check = 0;
  double time_at_check = 0.0;

  // ---- setup ----
  void set_constants() {
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        sigma[a][b] = model.contact_distance(a, b);
        const double ma = model.mass(a), mb = model.mass(b);
        mu[a][b] = mb / (ma + mb);  // mu_ba in the docs' notation: the share of i=a's velocity change
        reduced_mass[a][b] = ma * mb / (ma + mb);
        alpha[a][b] = model.restitution(a, b);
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
      throw InvalidParameter("N", static_cast<double>(P.size()), "(larger: " + m.str() + ")");
    }
    wx = Lx / ncx;
    wy = Ly / ncy;
    head.assign(static_cast<size_t>(ncx) * ncy, -1);
    neighbours.assign(head.size(), {});
    neighbour_count.assign(head.size(), 0);
    for (int cy = 0; cy < ncy; ++cy)
      for (int cx = 0; cx < ncx; ++cx) {
        const int c = cy * ncx + cx;
        int k = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) neighbours[c][k++] = ((cy + dy + ncy) % ncy) * ncx + (cx + dx + ncx) % ncx;
        neighbour_count[c] = 9;
      }
  }

  double phase(std::uint32_t id) const {
    return 1.0 - detail::uniform01(detail::philox(seed, detail::Stream::bath_phase, id, 0).v[0]);  // [0, 1)
  }
  double kick_time_of(const Particle& p) const {
    return model.gamma > 0.0 ? (static_cast<double>(p.kick_index) + phase(p.id)) * model.bath_interval : kInf;
  }
  void first_kick_index(Particle& p) const {
    if (model.gamma <= 0.0) return;
    const double ph = phase(p.id);
    double k = std::floor(now / model.bath_interval - ph) + 1.0;
    if (k < 0) k = 0;
    p.kick_index = static_cast<std::uint64_t>(k);
    while ((static_cast<double>(p.kick_index) + ph) * model.bath_interval <= now) ++p.kick_index;
  }

  double scale_at(double t) const { return scale_ref + rate * (t - t_ref); }

  // ---- heap (min on (event_time, index)) ----
  bool earlier(std::int32_t a, std::int32_t b) const {
    const double ta = P[a].event_time, tb = P[b].event_time;
    return ta < tb || (ta == tb && a < b);
  }
  void heap_swap(int i, int j) {
    std::swap(heap[i], heap[j]);
    P[heap[i]].heap_pos = i;
    P[heap[j]].heap_pos = j;
  }
  void sift_up(int i) {
    while (i > 0) {
      const int parent = (i - 1) >> 1;
      if (!earlier(heap[i], heap[parent])) break;
      heap_swap(i, parent);
      i = parent;
    }
  }
  void sift_down(int i) {
    const int n = static_cast<int>(heap.size());
    while (true) {
      const int l = 2 * i + 1;
      if (l >= n) break;
      int m = l;
      if (l + 1 < n && earlier(heap[l + 1], heap[l])) m = l + 1;
      if (!earlier(heap[m], heap[i])) break;
      heap_swap(i, m);
      i = m;
    }
  }
  void heap_update(std::int32_t i) {
    sift_up(P[i].heap_pos);
    sift_down(P[i].heap_pos);
  }

  // ---- cells ----
  void cell_insert(std::int32_t i, std::int32_t c) {
    Particle& p = P[i];
    p.cell = c;
    p.prev = -1;
    p.next = head[c];
    if (head[c] >= 0) P[head[c]].prev = i;
    head[c] = i;
  }
  void cell_remove(std::int32_t i) {
    Particle& p = P[i];
    if (p.prev >= 0) P[p.prev].next = p.next;
    else head[p.cell] = p.next;
    if (p.next >= 0) P[p.next].prev = p.prev;
  }
  int cell_of(double x, double y) const {
    int cx = static_cast<int>(x / wx), cy = static_cast<int>(y / wy);
    cx = std::clamp(cx, 0, ncx - 1);
    cy = std::clamp(cy, 0, ncy - 1);
    return cy * ncx + cx;
  }

  void advance(Particle& p) const {
    const double dt = now - p.t;
    p.x += p.vx * dt;
    p.y += p.vy * dt;
    p.t = now;
  }

  // ---- prediction ----
  void predict(std::int32_t i) {
    Particle& p = P[i];
    const double dti = now - p.t;
    const double xi = p.x + p.vx * dti, yi = p.y + p.vy * dti;
    // Cell crossing, relative to the logical cell's bounds.
    const int cx = p.cell % ncx, cy = p.cell / ncx;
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
    std::uint32_t partner_counter = 0;
    if (p.kick_time - now < best) {
      best = p.kick_time - now;
      type = kKick;
    }
    const double s_now = scale_at(now);
    const int a = p.species;
    const double halfLx = 0.5 * Lx, halfLy = 0.5 * Ly;
    const auto& nb = neighbours[p.cell];
    for (int k = 0; k < 9; ++k) {
      for (std::int32_t j = head[nb[k]]; j >= 0; j = P[j].next) {
        if (j == i) continue;
        const Particle& q = P[j];
        const double dtj = now - q.t;
        double dx = q.x + q.vx * dtj - xi, dy = q.y + q.vy * dtj - yi;
        if (dx > halfLx) dx -= Lx; else if (dx < -halfLx) dx += Lx;
        if (dy > halfLy) dy -= Ly; else if (dy < -halfLy) dy += Ly;
        const double dvx = q.vx - p.vx, dvy = q.vy - p.vy;
        const double b = dx * dvx + dy * dvy;
        const double sig0 = sigma[a][q.species];
        const double sig = sig0 * s_now;
        const double C = dx * dx + dy * dy - sig * sig;
        double t;
        if (rate == 0.0) {
          if (b >= 0.0) continue;  // moving apart
          if (C <= 0.0) {
            t = 0.0;  // round-off overlap while approaching: collide now
          } else {
            if (C >= -2.0 * b * best) continue;  // t >= C / (-2b) >= best: no sqrt needed
            const double v2 = dvx * dvx + dvy * dvy;
            const double disc = b * b - v2 * C;
            if (disc <= 0.0) continue;
            t = C / (-b + std::sqrt(disc));
          }
        } else {
          const double grow = sig0 * rate;  // d(sigma s)/dt
          const double B = b - sig * grow;
          const double A = dvx * dvx + dvy * dvy - grow * grow;
          if (C <= 0.0) {
            if (B >= 0.0) continue;
            t = 0.0;
          } else {
            if (B >= 0.0 && A >= 0.0) continue;
            const double disc = B * B - A * C;
            if (disc < 0.0) continue;
            t = C / (-B + std::sqrt(disc));
          }
        }
        if (t < best) {
          best = t;
          type = kCollision;
          partner = j;
          partner_counter = q.counter;
        }
      }
    }
    p.event_type = type;
    p.partner = partner;
    p.partner_counter = partner_counter;
    p.crossing = crossing;
    p.event_time = type == kKick ? p.kick_time : now + best;
  }

  // ---- event handlers ----
  void collide(std::int32_t i, std::int32_t j) {
    Particle& p = P[i];
    Particle& q = P[j];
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
      if (un >= 0.0) return;  // not approaching (a t = 0 prediction of a separating pair)
      double alpha_eff = alpha[a][b];
      if (alpha_eff < 1.0 && -un < guard_velocity) {
        alpha_eff = 1.0;  // inelastic-collapse guard (docs/sampler.md §4)
        ++stats.guarded_elastic;
      }
      impulse = -(1.0 + alpha_eff) * mred * un;
    } else {
      // Growing disks: reflect the normal velocity in the frame of the growing contact.
      const double grow = sigma[a][b] * rate;
      if (un - grow >= 0.0) return;
      impulse = 2.0 * mred * (grow - un);
    }
    const double ia = impulse / model.mass(a), ib = impulse / model.mass(b);
    p.vx -= ia * nx;
    p.vy -= ia * ny;
    q.vx += ib * nx;
    q.vy += ib * ny;
    ++p.counter;
    ++q.counter;
    const int pair = pair_index(a, b);
    ++stats.collisions[pair];
    stats.virial[pair] += r * impulse;
  }

  void cross(std::int32_t i) {
    Particle& p = P[i];
    advance(p);
    int cx = p.cell % ncx, cy = p.cell / ncx;
    switch (p.crossing) {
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
    Particle& p = P[i];
    advance(p);
    const auto r = detail::philox(seed, detail::Stream::bath_kick, p.id, p.kick_index);
    double n1, n2;
    detail::two_normals(r.v[0], r.v[1], n1, n2);
    const double sd = kick_sd[p.species];
    p.vx = p.vx * decay + sd * n1;  // exact Ornstein-Uhlenbeck update (docs/sampler.md Eq. S1)
    p.vy = p.vy * decay + sd * n2;
    ++p.counter;
    ++p.kick_index;
    p.kick_time = kick_time_of(p);
    ++stats.kicks;
  }

  void check_rate() {
    const double elapsed = now - time_at_check;
    const std::uint64_t collisions = stats.total_collisions() - collisions_at_check;
    const double limit = rate_limit * static_cast<double>(P.size()) * elapsed;
    if (static_cast<double>(collisions) > limit && collisions > 100 * P.size()) {
      std::ostringstream m;
      m << "collision rate runaway at t = " << now << ": " << collisions << " collisions in " << elapsed
        << " time units for " << P.size() << " particles (limit " << rate_limit
        << " per particle per time unit). "
        << (rate != 0.0 ? "The growing disks jammed: the target area fraction is not reachable from this start."
                        : "Inelastic collapse: raise --elastic-threshold or alpha.");
      throw SimulationError(m.str());
    }
    events_since_check = 0;
    collisions_at_check = stats.total_collisions();
    time_at_check = now;
  }

  void run_until(double t_stop) {
    if (!(t_stop >= now)) throw InvalidParameter("time", t_stop, "[now, inf) with now = " + std::to_string(now));
    while (!heap.empty()) {
      const std::int32_t i = heap[0];
      Particle& p = P[i];
      if (p.event_time > t_stop) break;
      now = p.event_time;
      switch (p.event_type) {
        case kCollision: {
          const std::int32_t j = p.partner;
          if (P[j].counter != p.partner_counter) {  // stale: the partner moved differently since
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
    }
    now = t_stop;
    if (events_since_check > 0 && now > time_at_check) check_rate();
  }

  // Everything at `now`, cells from positions, every event predicted, heap rebuilt.
  void rebuild() {
    std::fill(head.begin(), head.end(), -1);
    for (std::int32_t i = static_cast<std::int32_t>(P.size()) - 1; i >= 0; --i) {
      Particle& p = P[i];
      advance(p);
      p.x = wrap(p.x, Lx);
      p.y = wrap(p.y, Ly);
      p.kick_time = kick_time_of(p);
      cell_insert(i, cell_of(p.x, p.y));
    }
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(P.size()); ++i) predict(i);
    heap.resize(P.size());
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(P.size()); ++i) {
      heap[i] = i;
      P[i].heap_pos = i;
    }
    for (int k = static_cast<int>(heap.size()) / 2 - 1; k >= 0; --k) sift_down(k);
    events_since_check = 0;
    collisions_at_check = stats.total_collisions();
    time_at_check = now;
  }

  void positions_now(std::vector<double>& x, std::vector<double>& y) const {
    x.resize(P.size());
    y.resize(P.size());
    for (size_t i = 0; i < P.size(); ++i) {
      const Particle& p = P[i];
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
  e.P.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Particle& p = e.P[i];
    p = Particle{};
    if (initial.species[i] > 1) throw InvalidParameter("species", initial.species[i], "{0 (S), 1 (L)}");
    for (double v : {initial.x[i], initial.y[i], initial.vx[i], initial.vy[i]})
      if (!std::isfinite(v)) throw InvalidParameter("configuration", "non-finite position or velocity", "(finite)");
    p.x = initial.x[i];
    p.y = initial.y[i];
    p.vx = initial.vx[i];
    p.vy = initial.vy[i];
    p.t = e.now;
    p.species = initial.species[i];
    p.id = static_cast<std::uint32_t>(i);
    e.first_kick_index(p);
  }
  e.set_cells();
  e.rebuild();
  check_no_overlaps();
}

void Simulation::run_until(double t) { engine_->run_until(t); }
double Simulation::time() const { return engine_->now; }
std::uint64_t Simulation::seed() const { return engine_->seed; }
const ModelParameters& Simulation::model() const { return engine_->model; }
std::size_t Simulation::size() const { return engine_->P.size(); }
const CollisionStatistics& Simulation::statistics() const { return engine_->stats; }
void Simulation::reset_statistics() {
  engine_->stats = CollisionStatistics{};
  engine_->collisions_at_check = 0;
}
void Simulation::resynchronize() { engine_->rebuild(); }
double Simulation::diameter_scale() const { return engine_->scale_at(engine_->now); }
std::size_t Simulation::memory_bytes() const {
  const Engine& e = *engine_;
  return e.P.capacity() * sizeof(Particle) + e.heap.capacity() * sizeof(std::int32_t) +
         e.head.capacity() * sizeof(std::int32_t) + e.neighbours.capacity() * sizeof(e.neighbours[0]) +
         e.neighbour_count.capacity();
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
  c.species.resize(e.P.size());
  c.vx.resize(e.P.size());
  c.vy.resize(e.P.size());
  for (size_t i = 0; i < e.P.size(); ++i) {
    c.species[i] = e.P[i].species;
    c.vx[i] = e.P[i].vx;
    c.vy[i] = e.P[i].vy;
  }
  return c;
}

void Simulation::check_no_overlaps(double tolerance) const {
  const Engine& e = *engine_;
  std::vector<double> x, y;
  e.positions_now(x, y);
  std::vector<std::int32_t> head(e.head.size(), -1), next(e.P.size(), -1);
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(e.P.size()); ++i) {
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
          const double sig = e.sigma[e.P[i].species][e.P[j].species] * s;
          if (r < sig * (1.0 - tolerance)) {
            std::ostringstream m;
            m.precision(17);
            m << "overlap at t = " << e.now << ": particles " << e.P[i].id << " and " << e.P[j].id << " at distance "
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
  for (auto& p : e.P) {
    e.advance(p);
    p.vx *= factor;
    p.vy *= factor;
    ++p.counter;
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
  w.put<std::uint64_t>(e.P.size());
  for (const Particle& p : e.P) {
    // Positions advanced to `now` (exact when saved right after resynchronize()).
    const double dt = e.now - p.t;
    w.put(p.x + p.vx * dt);
    w.put(p.y + p.vy * dt);
    w.put(p.vx);
    w.put(p.vy);
    w.put(p.kick_index);
    w.put(p.id);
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
  const auto n = r.get<std::uint64_t>();
  e->set_constants();
  e->P.resize(n);
  for (auto& p : e->P) {
    p = Particle{};
    p.x = r.get<double>();
    p.y = r.get<double>();
    p.vx = r.get<double>();
    p.vy = r.get<double>();
    p.kick_index = r.get<std::uint64_t>();
    p.id = r.get<std::uint32_t>();
    p.counter = r.get<std::uint32_t>();
    p.species = r.get<std::uint8_t>();
    p.t = e->now;
  }
  if (r.position() != body.size()) throw SimulationError("state: trailing data");
  e->set_cells();
  e->rebuild();
  return Simulation(std::move(e));
}

}  // namespace granmix::sim
