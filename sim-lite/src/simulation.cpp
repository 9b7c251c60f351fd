// The public face of the EDMD engine (granmix/sim/simulation.hpp): validation of
// what a caller hands in, and read access. The engine itself is engine/engine.hpp
// (docs/sampler.md §2-4); its state I/O is engine/state_io.cpp.
#include "granmix/sim/simulation.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "engine/engine.hpp"
#include "engine/testing.hpp"

namespace granmix::sim {

using engine::Cold;
using engine::Hot;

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
  if (n >= static_cast<size_t>(engine::kMaxParticles))
    throw ParameterError("N", static_cast<double>(n), "[2, 2^27)");
  if (initial.x.size() != n || initial.y.size() != n || initial.vx.size() != n || initial.vy.size() != n)
    throw ParameterError("configuration", "inconsistent array sizes", "(one x, y, vx, vy per particle)");
  // Normal, not merely positive: a subnormal box length overflows every position / L.
  if (!(initial.Lx > 0 && initial.Ly > 0 && std::isnormal(initial.Lx) && std::isnormal(initial.Ly)))
    throw ParameterError("box", format_number(initial.Lx) + " x " + format_number(initial.Ly),
                         "(0, inf)^2, finite and not subnormal");
  // The event calendar orders times by their bit patterns, which order like the numbers only
  // for times >= 0 (engine/event_calendar.hpp): a start at a negative time (a start file's
  // Time= key) would process events out of order.
  if (!(std::isfinite(initial.time) && initial.time >= 0.0))
    throw ParameterError("start time", initial.time, "[0, inf) (the configuration's time, e.g. an extended-XYZ Time= key)");
  e.Lx = initial.Lx;
  e.Ly = initial.Ly;
  e.now = initial.time;
  e.kinetic_time = initial.time;
  e.t_ref = initial.time;
  e.scale_ref = diameter_scale;
  e.set_constants();
  e.H.resize(n);
  e.C.resize(n);
  e.t_origin = e.now;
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
    pc.species = initial.species[i];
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
  engine_->kicks_at_check = 0;
}
void Simulation::resynchronize() { engine_->rebuild(); }
double Simulation::diameter_scale() const { return engine_->scale_at(engine_->now); }
double Simulation::thermal_speed() const { return engine_->thermal_speed(); }
std::size_t Simulation::memory_bytes() const {
  const Engine& e = *engine_;
  return e.H.capacity() * sizeof(Hot) + e.C.capacity() * sizeof(Cold) + (e.lazy_calendar_on ? e.lazy_calendar.memory_bytes() : e.list_calendar.memory_bytes()) +
         e.lists.memory_bytes();
}

double Simulation::mean_list_length() const { return engine_->lists.mean_length(engine_->size()); }
double Simulation::list_shell() const { return engine_->shell / engine_->model.max_contact_distance(); }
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
    c.species[id] = e.C[i].species;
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
  std::vector<std::int32_t> head(e.lists.cell_count(), -1), next(e.size(), -1);
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(e.size()); ++i) {
    const int c = e.lists.cell_of(x[i], y[i]);
    next[i] = head[c];
    head[c] = i;
  }
  const double s = e.scale_at(e.now);
  for (size_t c = 0; c < head.size(); ++c)
    for (std::int32_t i = head[c]; i >= 0; i = next[i])
      for (int k = 0; k < 9; ++k)
        for (std::int32_t j = head[e.lists.stencil(static_cast<int>(c))[k]]; j >= 0; j = next[j]) {
          if (j <= i) continue;
          double dx = x[j] - x[i], dy = y[j] - y[i];
          dx -= e.Lx * std::nearbyint(dx / e.Lx);
          dy -= e.Ly * std::nearbyint(dy / e.Ly);
          const double r = std::sqrt(dx * dx + dy * dy);
          const double sig = e.sigma[e.C[i].species][e.C[j].species] * s;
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
    Engine::Hot& p = e.H[i];
    const double x = e.x_now(p), y = e.y_now(p);
    p.vx *= factor;
    p.vy *= factor;
    e.set_position_now(p, x, y);
  }
  e.rebuild();
}

namespace testing {
void EngineAccess::set_batched_kick_prediction(Simulation& simulation, bool on) {
  simulation.engine_->batched_kick_prediction = on;
}
std::vector<EngineAccess::PendingEvent> EngineAccess::pending_events(const Simulation& simulation) {
  const Simulation::Engine& e = *simulation.engine_;
  std::vector<PendingEvent> events(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    const auto& c = e.C[i];
    events[c.id] = {c.event_time, c.event_type == engine::kCollision ? std::int64_t{e.C[c.partner].id} : -1};
  }
  return events;
}
void EngineAccess::set_pair_scan(Simulation& simulation, engine::PairScan scan) {
  simulation.engine_->pair_scan = scan;
  simulation.engine_->choose_pair_scan();
}
void EngineAccess::set_upcoming_prefetch(Simulation& simulation, bool on) { simulation.engine_->prefetch_upcoming_records = on; }
void EngineAccess::set_calendar_prefetch(Simulation& simulation, int request) {
  Simulation::Engine& e = *simulation.engine_;
  e.calendar_prefetch_request = request;
  if (request >= 0) e.prefetch_calendar = request == 1;
  e.lazy_calendar.set_look_ahead(e.prefetch_calendar);
}
void EngineAccess::set_neighbour_prefetch_ahead(Simulation& simulation, int request) {
  Simulation::Engine& e = *simulation.engine_;
  e.neighbours_ahead_request = request;
  if (request >= 0) e.prefetch_neighbours_ahead = request == 1;
}
void EngineAccess::set_event_stamps(Simulation& simulation, std::uint32_t stamp, std::uint32_t horizon) {
  Simulation::Engine& e = *simulation.engine_;
  if (horizon == 0 || horizon > engine::tuning::kStampHorizon)
    throw ParameterError("stamp horizon", static_cast<double>(horizon), "[1, 2^30 - 1]");
  // Shift every stamp in use by the same amount: the same comparisons.
  const std::uint32_t shift = stamp - e.stamp;
  for (auto& c : e.C) c.changed_at += shift, c.predicted_at += shift;
  e.stamp = stamp;
  e.stamp_horizon = horizon;
}
void EngineAccess::set_lazy_calendar(Simulation& simulation, int request) {
  Simulation::Engine& e = *simulation.engine_;
  e.lazy_calendar_request = request;
  const bool on = request >= 0 ? request == 1 : e.lazy_calendar_on;
  if (e.lazy_calendar_on == on) return;
  e.lazy_calendar_on = on;
  e.queue_build();
}
void EngineAccess::set_huge_pages(bool on) { engine::huge_pages_wanted() = on; }
std::size_t EngineAccess::huge_page_bytes() {
  // AnonHugePages of this process (kB in /proc/self/smaps_rollup); 0 where there is none.
  std::ifstream in("/proc/self/smaps_rollup");
  std::string key;
  std::size_t kb = 0;
  while (in >> key) {
    if (key == "AnonHugePages:") {
      in >> kb;
      return kb * 1024;
    }
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return 0;
}
void EngineAccess::set_neighbour_prefetch(Simulation& simulation, int request) {
  simulation.engine_->prefetch_request = request;
  simulation.engine_->rebuild();
}
}  // namespace testing

}  // namespace granmix::sim
