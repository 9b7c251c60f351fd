// Exact engine states for checkpoints (docs/sampler.md §7): Simulation::state() and
// from_state(), a checksummed binary record that restores the run bit for bit, and
// every restored number checked before the engine trusts it.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "binary_io.hpp"
#include "engine/engine.hpp"

namespace granmix::sim {

using engine::Cold;
using engine::Hot;

namespace {
// v3: the bath kicks draw ziggurat normals; a v2 state resumed here would continue
// with another noise stream than the run that wrote it, so it is refused.
// v5: CollisionStatistics carries the kinetic-energy time integral.
// v6: the model's kick schedule (docs/sampler.md §3).
constexpr char kStateMagic[] = "granmix-sim-state-v6";
}  // namespace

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
  w.put(static_cast<std::uint8_t>(e.model.kick_schedule));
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
    // Positions advanced to `now` and wrapped into the box, as resynchronize() leaves them (so a
    // state saved right after it restores the run exactly, and any other one is still valid).
    w.put(engine::wrap(e.x_now(p), e.Lx));
    w.put(engine::wrap(e.y_now(p), e.Ly));
    w.put(p.vx);
    w.put(p.vy);
    w.put(e.C[i].kick_index);
    w.put(e.C[i].id);
    w.put(std::uint32_t{0});  // was the collision counter: stale events are judged by stamps, reset on restore
    w.put(e.C[i].species);
  }
  w.put(detail::fnv1a(w.buffer()));
  return std::move(w.buffer());
}

Simulation Simulation::from_state(std::string_view state) {
  if (state.size() < sizeof(std::uint64_t)) throw InputError("state: too short");
  const std::string_view body = state.substr(0, state.size() - sizeof(std::uint64_t));
  std::uint64_t stored;
  std::memcpy(&stored, state.data() + body.size(), sizeof stored);
  if (stored != detail::fnv1a(body)) throw InputError("state: checksum mismatch (corrupted or truncated checkpoint)");
  detail::BinaryReader r(body);
  if (r.get_string() != kStateMagic) throw InputError("state: not a granmix simulation state (or another version)");
  auto e = std::make_unique<Engine>();
  e->model.size_ratio = r.get<double>();
  if (r.get<std::uint8_t>()) e->model.mass_ratio = r.get<double>(); else r.get<double>();
  if (r.get<std::uint8_t>()) e->model.sigma_LS = r.get<double>(); else r.get<double>();
  e->model.additive = r.get<std::uint8_t>();
  e->model.alpha = r.get<std::array<double, 3>>();
  e->model.gamma = r.get<double>();
  e->model.bath_temperature = r.get<double>();
  e->model.bath_interval = r.get<double>();
  e->model.kick_schedule = static_cast<KickSchedule>(r.get<std::uint8_t>());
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
  if (n > body.size()) throw InputError("state: implausible particle count");
  // A checksum detects corruption, not a state that was valid when written by another build
  // or crafted: every restored number is checked before the engine trusts it.
  auto bad = [](const std::string& field, const std::string& why) {
    throw InputError("state: " + field + " " + why + " (not a state this engine wrote)");
  };
  if (n < 2 || n >= static_cast<std::uint64_t>(engine::kMaxParticles)) bad("N = " + std::to_string(n), "outside [2, 2^27)");
  if (!(std::isfinite(e->Lx) && std::isfinite(e->Ly) && e->Lx > 0 && e->Ly > 0))
    bad("box " + format_number(e->Lx) + " x " + format_number(e->Ly), "is not finite and positive");
  // More than ~1e8 area per disk would ask the cell grid for absurd memory.
  if (e->Lx * e->Ly > 1e8 * static_cast<double>(n)) bad("box", "is implausibly large for N disks");
  for (auto [name, v] : {std::pair<const char*, double>{"time", e->now}, {"t_ref", e->t_ref}, {"rate", e->rate},
                         {"rate_limit", e->rate_limit}})
    if (!std::isfinite(v)) bad(name, "is not finite");
  if (e->now < 0.0) bad("time " + format_number(e->now), "is negative (event times are >= 0)");
  for (double v : e->stats.kinetic_time_integral)
    if (!(std::isfinite(v) && v >= 0)) bad("kinetic-energy time integral", "is not finite and >= 0");
  e->kinetic_time = e->now;
  if (!(e->scale_ref > 0 && e->scale_ref <= 1)) bad("diameter scale " + format_number(e->scale_ref), "outside (0, 1]");
  e->set_constants();
  e->H.resize(n);
  e->C.resize(n);
  e->t_origin = e->now;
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
    r.get<std::uint32_t>();  // the former collision counter (see state())
    c.species = r.get<std::uint8_t>();
    const std::string who = "particle " + std::to_string(i);
    if (c.species > 1) bad(who, "has species " + std::to_string(c.species));
    if (!(std::isfinite(p.vx) && std::isfinite(p.vy) && std::hypot(p.vx, p.vy) <= e->speed_bound(c.species)))
      bad(who, "has a non-finite velocity or one above 1e6 sqrt(T_b / m)");
    if (!(p.x >= 0 && p.x < e->Lx && p.y >= 0 && p.y < e->Ly)) bad(who, "is outside the box");
    if (c.id >= n) bad(who, "has id " + std::to_string(c.id) + " >= N");
  }
  if (r.position() != body.size()) throw InputError("state: trailing data");
  if (e->model.gamma > 0.0) {
    // Each particle's next kick is the first at or after now (an earlier one would step time back);
    // with synchronous kicks every particle's is the same.
    for (size_t i = 0; i < n; ++i) {
      const double next = e->kick_time_of(e->C[i]);
      if (!(next >= e->now && next - e->model.bath_interval <= e->now * (1 + 1e-12) + 1e-300))
        bad("particle " + std::to_string(i), "has its next kick at " + format_number(next) + ", not within one dt after t = " +
                                                 format_number(e->now));
      if (e->synchronous_kicks() && e->C[i].kick_index != e->C[0].kick_index)
        bad("particle " + std::to_string(i), "has another kick index than particle 0 under synchronous kicks");
    }
  }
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
  try {
    restored.check_no_overlaps();
  } catch (const SimulationError& e) {  // overlapping disks in the file: a bad input, not a failed run
    throw InputError(std::string("state: ") + e.what());
  }
  return restored;
}

}  // namespace granmix::sim
