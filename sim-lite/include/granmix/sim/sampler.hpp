#pragma once
// The measurement driver (docs/sampler.md §6-7), freud-style: build with a
// Simulation and options, run(), read the result. Equilibration, then a
// production phase split into blocks; every average carries a block-averaging
// error. Checkpoints are atomic and resuming reproduces the uninterrupted run bit
// for bit.
#include <algorithm>
#include <cmath>
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "granmix/core/statistics.hpp"
#include "granmix/sim/observables.hpp"
#include "granmix/sim/simulation.hpp"

namespace granmix::sim {

struct SampleOptions {
  double equilibrate = 5.0;       // time before measuring
  double time = 20.0;             // production time
  double sample_interval = 0.1;   // between snapshots (rounded so it divides a block)
  int blocks = 10;                // block averaging
  // Snapshots per block: sample_interval rounded so a block holds a whole number (at least one).
  int samples_per_block() const {
    return std::max(1, static_cast<int>(std::lround((time / blocks) / sample_interval)));
  }
  // The interval the snapshots come at (what summary.json calls snapshot_interval).
  double snapshot_interval() const { return (time / blocks) / samples_per_block(); }
  double checkpoint_every = 0.0;  // 0: no checkpoints (simulation time between them)
  std::string checkpoint_path;    // required when checkpoint_every > 0
  double order_cutoff = 1.25;     // neighbour cutoff of q4/q6 in sigma_L
  double profile_bin = 2.2;       // x-profile bin width in sigma_L
  bool align_profiles = false;    // centre the crystalline slab before binning (coexistence runs)
  double contact_bin = 0.005;     // g_ij(r) shell width near contact, in units of sigma_ij
  int contact_bins = 10;          // shells used by the extrapolation to contact (Eq. S5)
  // Run length chosen by the data (docs/sampler.md §6a). With any target_error > 0 the
  // production runs `time` first, then block by block (blocks of time / blocks) until the
  // relative standard error of every targeted observable is <= its target or the production
  // reaches max_time. Errors come from the statistical inefficiency (core/statistics.hpp);
  // snapshots and blocks before the detected end of equilibration are discarded.
  // Order of kTargetNames: T_S, T_L, chi_SS, chi_LS, chi_LL; 0 = not targeted.
  std::array<double, 5> target_error{};
  double max_time = 0.0;  // production limit of a targeted run, >= time (required then)
  bool targeted() const;
  void validate() const;  // throws ParameterError naming the option (its CLI flag)
  bool IsValid(std::string* error) const;
};

inline constexpr const char* kTargetNames[5] = {"T_S", "T_L", "chi_SS", "chi_LS", "chi_LL"};

using granmix::Estimate;  // core/statistics.hpp
using granmix::EquilibratedSeries;

// One production snapshot: the instantaneous T_S, T_L, T, q4, F_S1 at t, and the time averages
// of T_S and T_L since the previous snapshot (from the engine's exact kinetic-energy integral).
struct TimeSeriesRow {
  double t, T_S, T_L, T, q4, F_S1;
  double T_S_time_average, T_L_time_average;
};


struct SampleResult {
  // Time averages over the production (docs/sampler.md §6: the kinetic energy integrated exactly
  // between events), errors over blocks; T_snapshot: the same from the snapshots alone.
  Estimate T_S, T_L, T;
  std::array<Estimate, 3> T_snapshot;  // T_S, T_L, T
  // chi: the collision route (Eq. S4, block averages), what the kinetic theory
  // consumes; chi_contact: g_ij(r) pooled over the run, extrapolated to contact
  // (jackknife error over blocks); chi_difference = chi - chi_contact (jackknife).
  std::array<Estimate, 3> chi_contact, chi, chi_difference;  // SS, LS, LL
  Estimate Z;
  Estimate q4, q6, F_S1;
  Estimate psi6;  // global hexatic order, all particles (hexatic_order)
  std::array<Estimate, 2> kurtosis;  // excess kurtosis of a velocity component, S and L
  // a2_i = <v^4>_i / (2 <v^2>_i^2) - 1 = kurtosis / 3 for an isotropic 2D distribution
  // (the Sonine cumulant of docs/kinetic-theory.md Eq. 31).
  std::array<Estimate, 2> a2;
  // Per ordered pair ij (SS, SL, LS, LL): collisions per unit time of one i particle with j
  // particles, and the mean energy one i particle loses per such collision (the error budget).
  std::array<Estimate, 4> collision_frequency, energy_loss_per_collision;
  // The production snapshots of T_S, T_L, T as time series: Chodera's equilibration detection and
  // the error from the statistical inefficiency (core/statistics.hpp), next to the block errors.
  std::array<EquilibratedSeries, 3> temperature_series;  // T_S, T_L, T
  double snapshot_interval = 0;  // time between the series' samples
  double phi = 0;
  std::size_t N = 0, N_S = 0, N_L = 0;
  double Lx = 0, Ly = 0;
  std::uint64_t collisions = 0;      // production phase
  std::uint64_t guarded_elastic = 0; // production collisions made elastic by the collapse guard
  double collisions_per_second = 0;  // production collisions / production wall-clock seconds
  double wall_seconds = 0;
  double production_start = 0, production_end = 0;
  int blocks = 0, samples_per_block = 0;
  // A targeted run (SampleOptions::target_error): what the stopping rule saw at the end.
  struct TargetReport {
    bool active = false;
    bool reached = false;              // every target met (else max_time ended the run)
    double equilibration_time = 0;     // detected end of equilibration, from production start
    int blocks_used = 0;               // blocks after it (the block estimates use only these)
    // Per kTargetNames entry: target, achieved relative error, correlation time (g - 1)/2 in
    // time units (T: snapshot series; chi: block series, 0 if below one block), effective samples.
    std::array<double, 5> target{}, relative_error{}, correlation_time{}, effective_samples{};
  };
  TargetReport target;
  std::vector<TimeSeriesRow> series;
  Profiles profiles;
};

using ProgressCallback = std::function<void(double fraction_done, double collisions_per_second, double eta_seconds)>;

class Sampler {
 public:
  Sampler(Simulation simulation, const SampleOptions& options);
  // Restores a checkpoint written by a Sampler (options included).
  static Sampler resume(const std::string& checkpoint_path);
  ~Sampler();
  Sampler(Sampler&&) noexcept;

  // Runs to the end (from wherever a resumed sampler stands).
  SampleResult run(const ProgressCallback& progress = nullptr);
  const Simulation& simulation() const;
  const SampleOptions& options() const;

  // Calls `frame` with the configuration at every `every`-th production snapshot (snapshot
  // k = 0, every, 2 every, ... counted from the start of production, so a resumed run calls
  // it at the same times). Not part of a checkpoint: set it again after resume().
  using FrameCallback = std::function<void(const Configuration&)>;
  void set_frame_callback(int every, FrameCallback frame);

  // When *flag becomes true (a signal handler sets it), run() writes a checkpoint at the
  // current time (if the sampler has a checkpoint path) and throws SamplerInterrupted. That
  // checkpoint resumes a valid continuation; bit-identical resumes come from the periodic
  // checkpoints (writing one resynchronizes the engine, which is part of the trajectory).
  void set_stop_flag(const std::atomic<bool>* flag);

  // Stops the run after the next checkpoint is written (tests use it to emulate a kill).
  void stop_after_checkpoints(int count);

 private:
  struct State;
  explicit Sampler(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// Thrown by Sampler::run when stop_after_checkpoints() stopped it.
class SamplerInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granmix::sim
