#pragma once
// Extended XYZ (docs/sampler.md §8): one frame = a count line, a comment line of key=value
// pairs (Lattice, Properties, Time, pbc) and one line per disk. granmix writes the columns
//   species:S:1 pos:R:3 velo:R:3 momenta:R:3 masses:R:1 radius:R:1 type:S:1
// with species H (small, S) and He (large, L): element symbols, so ASE reads the file
// (positions, cell, pbc, masses, and velocities from momenta / masses), OVITO reads velo and
// radius, and `type` keeps granmix's own S/L. The reader is a parser of the format (columns
// by their Properties names, any order), not of granmix's output only.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "granmix/sim/model.hpp"

namespace granmix::sim {

// One frame's text (17 significant digits: a frame read back is the same doubles).
std::string format_xyz_frame(const Configuration& c, const ModelParameters& model);

// Every frame of an extended-XYZ file. Species from a `type` column (S/L), else from
// `species`: S/L or granmix's element mapping H/He. Velocities from `velo`/`vel`/
// `velocities`, else momenta / masses, else zero. A rectangular Lattice is required.
// Throws InputError naming file, frame, line and field for a malformed file; a frame cut
// off at the end of the file (a run killed while writing) is an error unless
// `drop_truncated_tail`, which drops it.
std::vector<Configuration> read_xyz_frames(const std::string& path, bool drop_truncated_tail = false);

// LAMMPS text dump (`dump atom/custom`; docs/sampler.md §8): every frame's ITEM: TIMESTEP
// (or ITEM: TIME, preferred when present), NUMBER OF ATOMS, BOX BOUNDS (orthogonal; a
// triclinic box "xy xz yz" is refused), ATOMS with named columns in any order: id, type,
// x|xs|xu (unscaled, scaled, unwrapped; likewise y), optional vx vy. Types map to species by
// `types` ("1=S,2=L" by default); atoms are sorted by id when there is an id column. Frame
// time: ITEM: TIME, else the timestep times `timestep` (1 by default). Throws InputError
// naming file, frame, line and field.
std::vector<Configuration> read_lammps_dump(const std::string& path, const std::string& types = "1=S,2=L",
                                            double timestep = 1.0);

// GSD, HOOMD-blue's format (file layer 2.x, HOOMD schema; docs/sampler.md §8), implemented from the
// published specification. Per frame: configuration/box (rectangular; tilts refused),
// configuration/dimensions (must be 2), particles/N, types, typeid, position (box centred on the
// origin, shifted to [0, L)), velocity (default 0); a chunk missing from a frame takes its frame-0
// value (the schema's rule). Types map to species by name: S and L, or `types` ("A=S,B=L").
// Frame time: log/time when present (granmix's files), else configuration/step times `timestep`.
// Throws InputError naming the file and what is wrong (truncated chunks, bad ids, shapes).
std::vector<Configuration> read_gsd_frames(const std::string& path, const std::string& types = "",
                                           double timestep = 1.0);

// The same reader frame by frame: the index is read once, each frame's chunks on demand into
// buffers reused between frames, and read() reuses the Configuration's storage, so an analysis
// of a long trajectory holds one frame at a time (what `granmix analyze` does for GSD).
class GsdReader {
 public:
  GsdReader(const std::string& path, const std::string& types = "", double timestep = 1.0);
  ~GsdReader();
  GsdReader(GsdReader&&) noexcept;
  GsdReader& operator=(GsdReader&&) noexcept;
  std::uint64_t frames() const;
  // Throws InputError as read_gsd_frames; ParameterError for a frame beyond frames().
  void read(std::uint64_t frame, Configuration& c);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// H5MD (HDF5; specification 1.1, docs/sampler.md §8) through the HDF5 C library: the particles
// group `group` (default: the only one under /particles) with box (attribute dimension = 2,
// rectangular edges, fixed or time-dependent), position (time-dependent: value [F, N, 2], time),
// optional velocity, and species (fixed [N] or time-dependent [F, N] integers, mapped by `types`,
// "1=S,2=L" by default). Positions are wrapped into [0, L). Throws InputError naming the file and
// the element; ParameterError when the group must be named.
std::vector<Configuration> read_h5md_frames(const std::string& path, const std::string& types = "1=S,2=L",
                                            const std::string& group = "");

// Writes a GSD trajectory that HOOMD, OVITO, freud and python3-gsd read: frame 0 carries the box,
// N, types S/L, typeid, mass, diameter; every frame position and velocity (float32, as the schema
// stores them), step = frame number, log/time = the simulation time. The header is rewritten
// after each frame, so a run killed while writing leaves the earlier frames readable. With
// `resume_after` >= 0 an existing file keeps its frames with time <= resume_after (rewritten
// atomically), as XyzTrajectoryWriter does.
class GsdTrajectoryWriter {
 public:
  GsdTrajectoryWriter(std::string path, const ModelParameters& model, double resume_after = -1);
  ~GsdTrajectoryWriter();
  void write(const Configuration& c);
  std::size_t frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::string path_;
  ModelParameters model_;
  std::unique_ptr<Impl> impl_;
  std::size_t frames_ = 0;
};

// Appends frames to an extended-XYZ trajectory. With `resume_after` >= 0 an existing file is
// first cut back to its frames with Time <= resume_after (written atomically), so a resumed
// run continues it without duplicated or torn frames; otherwise the file is started anew.
class XyzTrajectoryWriter {
 public:
  XyzTrajectoryWriter(std::string path, const ModelParameters& model, double resume_after = -1);
  void write(const Configuration& c);  // appends one frame and flushes it to the kernel
  std::size_t frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  ModelParameters model_;
  std::size_t frames_ = 0;
};

// The writer a trajectory file's extension asks for (.gsd: GsdTrajectoryWriter, else
// XyzTrajectoryWriter), as a frame callback that owns it (Sampler::set_frame_callback).
std::function<void(const Configuration&)> trajectory_frame_writer(const std::string& path, const ModelParameters& model,
                                                                  double resume_after = -1);

}  // namespace granmix::sim
