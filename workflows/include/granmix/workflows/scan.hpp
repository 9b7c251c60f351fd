#pragma once
// A scan: the sampler over a phi grid on the fluid and/or S1 branch, points in parallel
// on threads, one chi-table row per point, resumable through a PointStore
// (docs/sampler.md §7). Across machines the CLI splits the points over MPI ranks
// (`rank`, `ranks`) and gathers the rows; nothing here knows MPI.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "granmix/sim/sampler.hpp"
#include "granmix/workflows/start.hpp"

namespace granmix::workflows {

struct ScanSetup {
  sim::ModelParameters model;
  StartSpec start;             // kind is set per point from its branch
  sim::SampleOptions sampling;
  std::uint64_t seed = 1;      // point k runs with seed + k (independent of ranks and threads)
  // Everything else a point's result depends on, as JSON (the CLI's run parameters):
  // part of each point's key in the store.
  std::string identity = "{}";
};

struct ScanPoint {
  std::size_t index = 0;  // position in the grid: fixes the seed and the row order
  std::string branch;     // "fluid" (disordered start) or "s1" (perfect S1 start)
  double phi = 0;
};

// The grid: the phi on the fluid branch, then those on the S1 branch (README, `granmix scan`):
//   "fluid", "s1": every phi on that branch;
//   "auto": each phi once, on the branch a homogeneous start can hold there: fluid up to
//           sim::kMaxFluidStartAreaFraction (0.82), S1 above;
//   "both": every phi on S1, and on the fluid branch where a fluid start exists (phi <= 0.82);
//           the phi left without a fluid point go to `without_fluid_start`.
// Throws ParameterError for another branch or no phi.
std::vector<ScanPoint> scan_points(const std::vector<double>& phis, const std::string& branch,
                                   std::vector<double>* without_fluid_start = nullptr);

struct ScanPointResult {
  bool ok = false;
  bool resumed = false;  // finished by an earlier run, read from the store
  std::string row;       // chi-table row (chi_table.hpp)
  std::string message;   // why it failed
};

struct ScanProgress {
  std::size_t done = 0, todo = 0, failed = 0, skipped = 0;
};

struct ScanOptions {
  unsigned jobs = 0;      // threads; 0 = cores / ranks_per_machine
  int rank = 0, ranks = 1, ranks_per_machine = 1;
  std::string work_dir;   // the PointStore directory ("" = no store: nothing resumes)
  std::string description;  // what the store is, in messages ("the scan output scan.csv")
  // Given whether this rank refuses the store (a foreign point file), whether any rank
  // does: the CLI passes an MPI all-reduce so every rank stops together.
  std::function<bool(bool)> any_rank_refuses;
  std::function<void(const ScanProgress&)> on_progress;                      // after each point
  // Within a point, at most every 0.5 s of wall time (the sampler's progress): the point, the
  // fraction of its run done, its collisions per second so far. Calls are serialised.
  std::function<void(const ScanPoint&, double fraction, double collisions_per_second)> on_point_progress;
  std::function<void(const ScanPoint&, const ScanPointResult&)> on_failure;  // a point failed
  void validate() const;
};

struct ScanSummary {
  std::vector<ScanPointResult> results;  // by point index; this rank's points filled
  std::size_t ran = 0, skipped = 0, failed = 0;
};

// Runs one point; never throws (a failure is reported in the result).
ScanPointResult run_scan_point(const ScanSetup& setup, const ScanPoint& point,
                               const sim::ProgressCallback& progress = nullptr);
// Runs this rank's points. Throws ParameterError / InputError before running anything.
ScanSummary run_scan(const ScanSetup& setup, const std::vector<ScanPoint>& points, const ScanOptions& options);

}  // namespace granmix::workflows
