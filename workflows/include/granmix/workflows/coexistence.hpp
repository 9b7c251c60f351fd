#pragma once
// Direct coexistence of the fluid and the S1 crystal (seed section "Direct phase
// coexistence"; docs/coexistence.md): an S1 slab filling the box in y with free space
// beside it in x, run to a steady state; profiles averaged with the slab centred; the
// phases found by the q4 criteria (Eq. C1) and by a tanh fit (Eq. C2), over independent
// replicas; optionally the lattice spacing calibrated until the crystal is strain-free.
// And the coexistence scan: the same over a grid of (alpha, T_b).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "granmix/core/statistics.hpp"
#include "granmix/sim/sampler.hpp"

namespace granmix::workflows {

struct CoexistenceOptions {
  double phi = 0.85;          // global area fraction (sets the free space beside the slab)
  double crystal_phi = 0.86;  // density of the initial slab when a_x / a_y are 0
  double a_x = 0, a_y = 0;    // slab lattice constants (0: from crystal_phi)
  std::size_t N = 2000;
  double aspect = 3.0;        // Lx / Ly
  int replicas = 3;           // replica k runs with seed + k
  double q4_solid = 0.96, q4_liquid = 0.5;  // bins above / below are crystal / liquid
  bool calibrate = false;
  int calibrate_iterations = 4;
  double strain_tolerance = 0.005;  // |a_x / a_y - 1| accepted as strain-free
  unsigned jobs = 0;                // replicas in parallel (0: cores)
  // Non-empty: replica k writes its frames to trajectory_file(trajectory, k) (GSD for .gsd, else
  // extended XYZ), every trajectory_every snapshots; with calibration, the last round's runs.
  std::string trajectory;
  int trajectory_every = 1;
  // Called after each replica (one at a time): the replica, how many are done, how many run
  // in this round (a calibration runs several rounds).
  std::function<void(const struct CoexistenceReplica&, int done, int total)> on_replica;
  // Within the runs, at most every 0.5 s per replica (serialised): replica k (0-based), the
  // fraction of its run done, its collisions per second so far.
  std::function<void(int replica, double fraction, double collisions_per_second)> on_replica_progress;
  void validate() const;            // throws ParameterError
};

// Replica k's trajectory file: ".r<k>" before the extension of `path` (run.gsd -> run.r0.gsd).
std::string trajectory_file(const std::string& path, int replica);

struct PhaseAverage {
  bool present = false;
  double phi = 0, T_S = 0, T_L = 0, T = 0;
};

struct CoexistenceReplica {
  std::uint64_t seed = 0;
  std::string error;    // non-empty: the replica failed
  std::string outcome;  // "coexistence", "all fluid" or "all crystal"
  sim::Profiles profile;
  PhaseAverage liquid, crystal;
  double crystal_fraction = 0;  // fraction of the box (bins) with q4 above the mid threshold
  bool tanh_ok = false;
  double tanh_phi_liq = 0, tanh_phi_sol = 0;
};

// A mean over the replicas that coexist, with its standard error and their count.
struct ReplicaAverage {
  Estimate value;
  std::size_t replicas = 0;
};

struct CalibrationStep {
  int iteration = 0;
  double a_y = 0, a_x_measured = 0, strain = 0, phi_sol = 0;
};

struct CoexistenceSummary {
  // "coexistence", "all fluid", "all crystal", "single phase (mixed outcomes)" or "failed".
  std::string outcome;
  std::optional<ReplicaAverage> phi_liq, phi_sol, phi_liq_tanh, phi_sol_tanh, T_liquid, T_crystal, T_S_liquid,
      T_S_crystal, T_L_liquid, T_L_crystal, T_crystal_minus_liquid, T_S_crystal_minus_liquid,
      T_L_crystal_minus_liquid, crystal_fraction;
  std::string hotter;  // theory::hotter_phase of the paired difference (needs >= 2 replicas)
  double a_x = 0, a_y = 0;
  std::vector<CalibrationStep> calibration;
  std::vector<CoexistenceReplica> replicas;
  int failed_replicas = 0;
  // The CLI's JSON (without provenance): every average as {mean, error, replicas}.
  std::string to_json() const;
  std::string BriefReport() const;
};

// Runs the replicas (and the calibration). Throws ParameterError for bad options,
// NoSolution when a calibration finds no crystal left; a failed replica is reported.
// Initial velocities at the bath's T_b.
CoexistenceSummary run_coexistence(const sim::ModelParameters& model, const sim::SampleOptions& sampling,
                                   const CoexistenceOptions& options, std::uint64_t seed);

// ---- the coexistence scan: run_coexistence over a grid of (alpha, T_b) ----
struct CoexistenceScanPoint {
  std::size_t index = 0;  // point k runs with seed + 1000 k (replica r: + r)
  double alpha = 1, Tb = 1;
};
// Every alpha at every T_b; alpha = 1 (the equilibrium reference) is added if missing.
std::vector<CoexistenceScanPoint> coexistence_scan_points(std::vector<double> alphas, const std::vector<double>& Tbs);

struct CoexistenceScanSetup {
  sim::ModelParameters model;  // alpha and T_b are set per point
  sim::SampleOptions sampling;
  CoexistenceOptions coexistence;
  std::uint64_t seed = 1;
  std::string identity = "{}";  // the rest of the run's parameters (JSON), part of each point's key
};

struct CoexistenceScanResult {
  bool resumed = false;
  std::string outcome;  // as CoexistenceSummary::outcome
  std::string json;     // CoexistenceSummary::to_json(), or {"outcome": "failed", "error": ...}
};

struct CoexistenceScanOptions {
  int rank = 0, ranks = 1;  // point k runs on rank k % ranks
  std::string work_dir;     // PointStore directory ("" = nothing resumes)
  std::string description;  // what the store is, in messages
  std::function<void(const CoexistenceScanPoint&, const CoexistenceScanResult&)> on_point;
};

// This rank's points, by index (others left empty).
std::vector<CoexistenceScanResult> run_coexistence_scan(const CoexistenceScanSetup& setup,
                                                        const std::vector<CoexistenceScanPoint>& points,
                                                        const CoexistenceScanOptions& options);
// The phase-diagram table: header and one row from a point's JSON.
std::string coexistence_scan_header();
std::string coexistence_scan_row(const CoexistenceScanPoint& point, const std::string& json);

}  // namespace granmix::workflows
