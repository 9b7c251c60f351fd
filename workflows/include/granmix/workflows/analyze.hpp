#pragma once
// Trajectory analysis (docs/sampler.md §9): the sampler's snapshot observables
// (sim::SnapshotSums) over the frames of a trajectory made by anyone — granmix, LAMMPS via
// a converter, ASE, DEM — block-averaged with errors, one chi-table-like row per trajectory,
// so that `analyze -> fit temperature --chi-model -> predict` is one pipeline. Frames hold
// no collisions: the collision-route chi_ij is not measured; chi_ij_contact is (Eq. S5).
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "granmix/core/statistics.hpp"
#include "granmix/sim/model.hpp"

namespace granmix::workflows {

struct AnalyzeOptions {
  int blocks = 10;          // the frames split into this many blocks for the errors, >= 2
  std::size_t skip = 0;     // frames dropped at the start (equilibration)
  double rc = 1.25;         // q4, q6 neighbour cutoff (large disks), as the sampler's --rc
  double contact_bin = 0.005;
  int contact_bins = 10;
  void validate() const;    // throws ParameterError
};

struct TrajectoryAnalysis {
  std::size_t frames = 0;   // analysed (after skip)
  std::size_t N = 0, N_S = 0, N_L = 0;
  double Lx = 0, Ly = 0, phi = 0;
  Estimate T_S, T_L, T, q4, q6, psi6, F_S1;
  std::array<Estimate, 2> kurtosis;      // excess kurtosis of a velocity component, S and L
  std::array<Estimate, 3> chi_contact;   // g_ij at contact, SS, LS, LL
  std::string BriefReport() const;
};

// Throws InputError when the frames change N, species or box (naming the frame), or are
// fewer than the blocks.
TrajectoryAnalysis analyze_frames(const std::vector<sim::Configuration>& frames, const sim::ModelParameters& model,
                                  const AnalyzeOptions& options);
// The same over `count` frames from any source, one at a time: frame(k) returns frame k, valid
// until the next call (a streaming reader such as sim::GsdReader keeps one frame in memory).
TrajectoryAnalysis analyze_frames(std::size_t count, const std::function<const sim::Configuration&(std::size_t)>& frame,
                                  const sim::ModelParameters& model, const AnalyzeOptions& options);

// The table `granmix analyze` writes: branch, phi, T_S, T_S_err, ..., chi_ij_contact(_err),
// q4, q6, psi6, F_S1 (with _err), kurtosis_S, kurtosis_L, frames.
std::string analysis_table_header();
std::string analysis_table_row(const std::string& branch, const TrajectoryAnalysis& a);

}  // namespace granmix::workflows
