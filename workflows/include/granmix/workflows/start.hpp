#pragma once
// Initial states by name, as the CLI and Python ask for them (docs/sampler.md §1):
// fluid | s1 | hex-patches | slab | an extended-XYZ file.
#include <cstdint>
#include <optional>
#include <string>

#include "granmix/sim/model.hpp"

namespace granmix::workflows {

struct StartSpec {
  std::string kind = "fluid";  // fluid | s1 | hex-patches | slab | path of an extended-XYZ file
  std::size_t N = 4000;
  double small_fraction = 0.5;  // x_S (s1 and slab need 0.5: one S per L)
  double aspect = 1.0;          // Lx / Ly
  double temperature = 25.0;    // of the initial Maxwellian velocities (the bath's T_b)
  double a_x = 0, a_y = 0;      // slab lattice constants; 0 = from crystal_phi
  double crystal_phi = 0.86;    // slab density when a_x / a_y are 0
  // A file start has its own N and x_S: values marked given here must agree with the file's
  // (check_file_start), unmarked ones are the defaults and give way to the file.
  bool N_given = false, xs_given = false;
  // Throws ParameterError naming the field (kind, N, xs, aspect, temperature) and its range.
  void validate() const;
};

// The configuration `spec` names at area fraction `phi`. Throws ParameterError.
sim::Configuration make_start(const sim::ModelParameters& model, const StartSpec& spec, double phi, std::uint64_t seed);

// Whether `kind` names a start file (not fluid | s1 | hex-patches | slab).
bool is_file_start(const std::string& kind);

// A start read from a file fixes N, x_S and phi: a value that says otherwise would be silently
// ignored, so N and x_S marked given in `spec`, and `phi` when given, must be the file's (within
// 1e-9); ParameterError naming N, xs or phi, its value, the file's and `source` (the CLI's
// "--init FILE") otherwise. Does nothing for a named start.
void check_file_start(const sim::Configuration& initial, const sim::ModelParameters& model, const StartSpec& spec,
                      std::optional<double> phi, const std::string& source);

// make_start, then check_file_start: the start `spec` names at `phi` (nullopt: only for a file
// start, which has its own), refused when a given N, x_S or phi contradicts a start file.
sim::Configuration make_checked_start(const sim::ModelParameters& model, const StartSpec& spec,
                                      std::optional<double> phi, std::uint64_t seed, const std::string& source);

// Trajectory frames are production snapshots: a frame every `every` time units (0: every snapshot)
// is every k-th snapshot of interval `interval`; `path` must end in .xyz, .extxyz (extended XYZ) or
// .gsd (HOOMD's GSD). Returns k; ParameterError (trajectory-every, trajectory) otherwise.
int trajectory_snapshots_per_frame(const std::string& path, double every, double interval);

// "fluid" or "s1": the branch a run from `kind` belongs to in a chi table.
std::string branch_of(const std::string& kind);

}  // namespace granmix::workflows
