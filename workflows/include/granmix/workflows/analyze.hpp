#pragma once
// Trajectory analysis (docs/sampler.md §9): the sampler's snapshot observables
// (sim::SnapshotSums) over the frames of a trajectory made by anyone — granmix, LAMMPS via
// a converter, ASE, DEM — block-averaged with errors, one chi-table-like row per trajectory,
// so that `analyze -> fit temperature -> predict` is one pipeline. Frames hold no collision
// events: the collision-route chi_ij is measured from the frames' velocities by counting the
// pairs that free flight brings to contact within a short horizon (Eq. S6), chi_ij_contact from
// g_ij(r) near contact (Eq. S5).
#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "granmix/core/statistics.hpp"
#include "granmix/sim/model.hpp"
#include "granmix/sim/observables.hpp"

namespace granmix::workflows {

struct AnalyzeOptions {
  int blocks = 10;          // the frames split into this many blocks for the errors, >= 2
  std::size_t skip = 0;     // frames dropped at the start (equilibration)
  double rc = 1.25;         // q4, q6 neighbour cutoff (large disks), as the sampler's --rc
  double contact_bin = 0.005;
  int contact_bins = 10;
  double profile_bin = 0;   // > 0: profiles along x in bins of about this width (sigma_L), as the sampler's
  double rdf_max = 0;       // > 0: partial g_ij(r) for r < rdf_max (sigma_L), in shells of rdf_bin
  double rdf_bin = 0.02;
  void validate() const;    // throws ParameterError
};

struct TrajectoryAnalysis {
  std::size_t frames = 0;   // analysed (after skip)
  std::size_t N = 0, N_S = 0, N_L = 0;
  double Lx = 0, Ly = 0, phi = 0;
  Estimate T_S, T_L, T, q4, q6, psi6, F_S1;
  std::array<Estimate, 2> kurtosis;      // excess kurtosis of a velocity component, S and L
  std::array<Estimate, 3> chi_contact;   // g_ij at contact, SS, LS, LL (Eq. S5)
  // The collision route from the frames' velocities (Eq. S6: free-flight approaches within
  // k tau, extrapolated to tau = 0); NaN when the frames carry no velocities.
  std::array<Estimate, 3> chi;
  double approach_horizon = 0;          // tau, chosen at the first analysed frame
  double overlapping_pairs = 0;         // pairs closer than sigma_ij per frame (skipped by Eq. S6)
  // Z = <P> A / (N <T>) per block (docs/sampler.md Eq. S3's definition) when every analysed frame
  // carries a pressure (or its virial part); NaN otherwise.
  Estimate Z{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  sim::Profiles profiles;               // with profile_bin > 0: phi(x), x_S(x), q4(x), T_S(x), T_L(x)
  std::vector<double> rdf_r;            // with rdf_max > 0: shell centres
  std::array<std::vector<Estimate>, 3> rdf;  // g_SS, g_LS, g_LL at rdf_r, errors over the blocks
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

// The table `granmix analyze` writes: branch, phi, T_S, T_S_err, ..., chi_ij(_err), chi_ij_contact(_err),
// q4, q6, psi6, F_S1 (with _err), kurtosis_S, kurtosis_L, frames.
// The chi_ij columns only `with_collision_route` (every row measured it: frames with velocities).
// Z, Z_err (after chi_LL_contact_err) only `with_pressure` (every row measured it).
std::string analysis_table_header(bool with_collision_route = true, bool with_pressure = false);
std::string analysis_table_row(const std::string& branch, const TrajectoryAnalysis& a, bool with_collision_route = true,
                               bool with_pressure = false);
// All three collision-route chi_ij finite (the frames carry velocities).
bool has_collision_route(const TrajectoryAnalysis& a);
// The profile and g_ij(r) tables `analyze --profile FILE`, `--rdf FILE` write (CSV with a header).
std::string profile_table(const TrajectoryAnalysis& a);
std::string rdf_table(const TrajectoryAnalysis& a);

// How to read a trajectory file (`granmix analyze --input-format --species --timestep --h5md-group`).
struct TrajectoryInput {
  std::string format = "auto";       // auto (by extension) | xyz | lammps | gsd | h5md
  std::string species = "1=S,2=L";   // LAMMPS atom types / GSD, H5MD type ids -> species
  double timestep = 1.0;             // LAMMPS, GSD: the time of one step (frames without a time)
  std::string h5md_group;            // H5MD: the particles group ("" = the only one)
};
// The format of `path`: `format` unless "auto", else by extension (.xyz/.extxyz: extended XYZ;
// .dump/.lammpstrj/.lammps: LAMMPS text dump; .gsd: GSD; .h5md/.h5: H5MD). ParameterError
// ("input-format", ...) for another extension or format.
std::string trajectory_format(const std::string& path, const std::string& format = "auto");
// Every frame of the file, whatever its format.
std::vector<sim::Configuration> read_trajectory(const std::string& path, const TrajectoryInput& input = {});
// analyze_frames over the file's frames (GSD streamed, one frame in memory; the others read
// whole). InputError messages start with the file's name.
TrajectoryAnalysis analyze_trajectory(const std::string& path, const sim::ModelParameters& model,
                                      const AnalyzeOptions& options, const TrajectoryInput& input = {});
// The branch of an analysed state: "s1" when most large disks sit in S1 order (F_S1 >= 0.5, the
// melted-S1 threshold theory::kMeltedFS1), else "fluid".
std::string analysis_branch(const TrajectoryAnalysis& analysis);

}  // namespace granmix::workflows
