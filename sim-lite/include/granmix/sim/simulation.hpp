#pragma once
// The event-driven engine (docs/sampler.md §2-4). Free flight and collisions are
// event-driven; the Langevin bath acts as exact Ornstein-Uhlenbeck kicks, one
// per particle every bath_interval at a particle-specific phase, each kick an
// event of its own (so a kick re-predicts one particle, not all N).
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "granmix/sim/model.hpp"

namespace granmix::sim {
namespace testing {
struct EngineAccess;
}  // namespace testing

// Cumulative counters since construction (or the last reset_statistics()).
struct CollisionStatistics {
  std::array<std::uint64_t, 3> collisions{};  // by pair: SS, LS, LL
  // sum over collisions of sigma_ij * mu_ij m_j (1 + alpha_eff) |g.n| = r_ij . Delta p_i:
  // the collisional virial (docs/sampler.md Eq. S3)
  std::array<double, 3> virial{};
  // Energy lost by species a in a-b collisions, by ordered pair 2a + b (SS, SL, LS, LL):
  // sum of m_a (v^2 - v'^2) / 2 (the error budget's per-collision loss, docs/sampler.md §5).
  std::array<double, 4> energy_loss{};
  // Time integral of each species' kinetic energy, int K_a dt (S, L), exact between events (K
  // changes only at collisions and kicks): the time-averaged temperatures of docs/sampler.md §6.
  std::array<double, 2> kinetic_time_integral{};
  std::uint64_t guarded_elastic = 0;  // collisions made elastic by the collapse guard
  std::uint64_t kicks = 0;
  std::uint64_t list_updates = 0;  // neighbour-list rebuilds (docs/sampler.md §2)
  std::uint64_t stale_events = 0;  // collision events invalidated by the partner's velocity change
  std::uint64_t total_collisions() const { return collisions[0] + collisions[1] + collisions[2]; }
};

class Simulation {
 public:
  // Validates the model and the configuration (N >= 2, box, no overlaps).
  // `seed` keys every random stream (counter-based Philox, docs/sampler.md §3).
  // `diameter_scale` < 1 starts with every contact distance shrunk by that factor
  // (for Lubachevsky-Stillinger growth, see set_diameter_scale).
  Simulation(const ModelParameters& model, const Configuration& initial, std::uint64_t seed,
             double diameter_scale = 1.0);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Runs the dynamics up to time t >= time().
  void run_until(double t);
  // When *flag becomes true, run_until returns early (within 2^20 events, well under a second)
  // at the current event time, and interrupted() says so until the next run_until. Not saved.
  void set_interrupt_flag(const std::atomic<bool>* flag);
  bool interrupted() const;
  double time() const;
  std::uint64_t seed() const;
  const ModelParameters& model() const;
  std::size_t size() const;

  // Every particle at time(), positions wrapped into the box. Does not change
  // the trajectory (positions are computed, not stored).
  Configuration configuration() const;
  const CollisionStatistics& statistics() const;
  void reset_statistics();

  // Brings every particle to time(), recomputes cells and every event. Part of
  // the trajectory: a run that resynchronizes at the same times (checkpoints do)
  // is bit-identical to one restored from a state saved there.
  void resynchronize();

  // Throws SimulationError naming the first pair closer than
  // sigma_ij (1 - relative_tolerance). Cell-based, O(N).
  void check_no_overlaps(double relative_tolerance = 1e-9) const;

  // Lubachevsky-Stillinger growth: every contact distance is sigma_ij * s(t),
  // s(t) = scale + rate (t - time()). rate = 0 freezes it. scale in (0, 1].
  void set_diameter_scale(double scale, double rate);
  double diameter_scale() const;
  // sqrt(T / m_L), T the larger of T_b and the kinetic temperature: the speed scale the
  // runaway test and the run-length check measure rates in.
  double thermal_speed() const;
  // Multiplies every velocity by factor (> 0) and re-predicts.
  void scale_velocities(double factor);

  // Exact state (binary, with a checksum) for checkpoints; from_state restores it.
  std::string state() const;
  static Simulation from_state(std::string_view state);

  // Bytes held by the engine (particle records, lists, calendar, cells), for benchmarks.
  std::size_t memory_bytes() const;
  // Neighbour lists (docs/sampler.md §2): the mean list length, and the shell
  // half-width d in units of the largest contact distance. d changes the speed,
  // not the physics; the default depends on the area fraction. Setting it
  // resynchronizes (as resynchronize()).
  double mean_list_length() const;
  double list_shell() const;
  void set_list_shell(double half_width);
  // Collisions per particle per thermal time sigma_L / sqrt(T / m_L) (T the larger of T_b
  // and the kinetic temperature; default 2e5) above which a run is stopped as an
  // inelastic collapse (or jamming during growth).
  void set_collision_rate_limit(double per_particle_per_thermal_time);

 private:
  friend struct testing::EngineAccess;  // test and benchmark knobs (sim-lite/src/engine/testing.hpp)
  struct Engine;
  explicit Simulation(std::unique_ptr<Engine> engine);
  std::unique_ptr<Engine> engine_;
};

}  // namespace granmix::sim
