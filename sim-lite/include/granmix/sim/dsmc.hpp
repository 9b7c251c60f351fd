#pragma once
// Direct simulation Monte Carlo of the homogeneous Boltzmann/Enskog equation of the
// same model (docs/dsmc.md): Bird's no-time-counter collisions of the binary mixture
// with the model's sigma_ij, alpha_ij, masses and Enskog factors chi_ij, an exact
// Ornstein-Uhlenbeck (or white-noise) bath, or free cooling with the energy rescaled
// every step so that the cooling state is stationary. No positions: it solves the
// kinetic equation without assuming a velocity distribution, and is the reference the
// Maxwellian and Sonine theories are checked against. Its own small engine, not the EDMD one.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "granmix/core/model.hpp"
#include "granmix/core/statistics.hpp"

namespace granmix::sim {

enum class DsmcDriving {
  langevin,     // dv = -gamma v dt + sqrt(2 gamma T_b / m) dW (docs/kinetic-theory.md Eq. 4)
  white_noise,  // dv = sqrt(2 gamma T_b / m) dW (Eq. 5), centre-of-mass velocity removed every step
  cooling,      // no bath: homogeneous cooling state, kinetic energy rescaled to its start every step
};
std::string to_string(DsmcDriving driving);
DsmcDriving parse_dsmc_driving(const std::string& name);  // "langevin" | "white-noise" | "cooling"

struct DsmcOptions {
  granmix::Mixture mixture;        // q, x_S, m_S/m_L, sigma_LS rule
  granmix::Restitution restitution;
  DsmcDriving driving = DsmcDriving::langevin;
  double gamma = 1.0;              // > 0 unless cooling
  double bath_temperature = 25.0;  // T_b; the initial temperature when cooling
  double area_fraction = 0.1;      // phi: sets the number densities n_i (Eq. 2)
  std::array<double, 3> chi{1.0, 1.0, 1.0};  // Enskog factors SS, LS, LL (1: Boltzmann)
  // Delta model (docs/kinetic-theory.md Eq. 40): g'.n = -alpha g.n + 2 Delta. With Delta > 0 the
  // Langevin bath may be off (gamma = 0); T_b is then only the initial temperature.
  double delta = 0.0;
  std::uint64_t particles = 20000;  // N (N_S = round(x_S N))
  // Time step: this fraction of min(mean free time of the fastest-colliding species at T_b,
  // 1/gamma). Strang splitting of bath and collisions: errors O(dt^2) (docs/dsmc.md §3).
  double time_step_factor = 0.1;
  double equilibrate = 10.0;  // time before averaging (cooling: collisions per particle)
  double time = 50.0;         // averaging time (cooling: collisions per particle)
  int blocks = 20;            // block averages for the standard errors, >= 2
  int sample_every = 5;       // steps between snapshots
  std::uint64_t seed = 1;

  void validate() const;  // throws granmix::ParameterError naming the option
  bool IsValid(std::string* error) const;
};

struct DsmcResult {
  Estimate T_S, T_L, T, T_ratio;  // T_i = m_i <v^2>_i / 2
  Estimate a2_S, a2_L;            // <v^4>_i / (2 <v^2>_i^2) - 1
  // Per particle of species i with species j (SS, SL, LS, LL): collision frequency and the
  // mean energy m_i (v_i'^2 - v_i^2)/2 species i loses per such collision (docs/dsmc.md §4).
  std::array<Estimate, 4> collision_frequency;
  std::array<Estimate, 4> energy_loss_per_collision;
  std::uint64_t N_S = 0, N_L = 0;
  double time_step = 0.0;
  std::uint64_t steps = 0, collisions = 0;  // steps: equilibration and production
  double production_time = 0.0;  // blocks x steps per block x time_step (in the time unit of --time)
  double collisions_per_second = 0.0;  // of this process's run (not of a resumed part)
  // The errors' honesty (docs/dsmc.md §4): per T_S, T_L, T the correlation time of its snapshot
  // series (time units of --time) and the independent samples in the production; 0 for an absent
  // species. Block errors are honest when blocks span several correlation times.
  double snapshot_interval = 0.0, block_time = 0.0;
  std::array<double, 3> correlation_time{}, effective_samples{};
};

// Progress: fraction of the whole run done.
using DsmcProgress = std::function<void(double fraction_done)>;

class Dsmc {
 public:
  explicit Dsmc(const DsmcOptions& options);
  // Restores a checkpoint written by run(); the run continues bit for bit.
  static Dsmc resume(const std::string& checkpoint_path);
  ~Dsmc();
  Dsmc(Dsmc&&) noexcept;

  // Checkpoint to `path` (atomically) every `every_steps` steps; 0 = never.
  void set_checkpoint(const std::string& path, std::uint64_t every_steps);
  // Tests: stop (throw DsmcInterrupted) after this many checkpoints.
  void stop_after_checkpoints(int count);
  DsmcResult run(const DsmcProgress& progress = nullptr);
  const DsmcOptions& options() const;
  double time_step() const;
  std::uint64_t total_steps() const;

 private:
  struct State;
  explicit Dsmc(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

class DsmcInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granmix::sim
