#pragma once
// A sampler run's directory (`granmix sample --out DIR`, Python's run_in_directory;
// docs/sampler.md §5, §7): run.json (the run's record: provenance, format, init) first,
// checkpoint.bin while it runs, and at the end timeseries.csv, profiles.csv, chi_table.csv
// (binary runs), final.xyz and, last, summary.json: its presence means every file is written.
// The CLI and Python write and resume the same directories.
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "granmix/sim/sampler.hpp"

namespace granmix {
class FileLock;
}

namespace granmix::workflows {

// A run's summary: sample_summary (records.hpp), the record's provenance, and a melted_warning
// when an S1 start melted (its chi-table row says s1, its F_S1 says fluid).
nlohmann::json run_summary(const sim::SampleResult& result, const sim::ModelParameters& model,
                           const nlohmann::json& record);
// The run's chi table: the model line of its provenance, the header, its one row.
std::string run_chi_table(const sim::SampleResult& result, const nlohmann::json& record);

class RunDirectory {
 public:
  // A fresh run in `dir` (created): takes its lock (one process per directory), removes an older
  // run's checkpoint.bin and summary.json (never left for a later resume), writes run.json.
  // `record` holds provenance.parameters (and, by the CLI, format and init).
  static RunDirectory create(const std::string& dir, const nlohmann::json& record);
  // An existing run: takes its lock and reads run.json. Throws ParameterError(flag, dir, ...) for
  // a directory without run.json.
  static RunDirectory open(const std::string& dir, const std::string& flag = "resume");
  RunDirectory(RunDirectory&&) noexcept;
  RunDirectory& operator=(RunDirectory&&) noexcept;
  ~RunDirectory();

  const std::string& path() const { return dir_; }
  const nlohmann::json& record() const { return record_; }
  std::string checkpoint_path() const { return checkpoint_path_in(dir_); }
  static std::string checkpoint_path_in(const std::string& dir);  // DIR/checkpoint.bin
  std::string summary_path() const;
  // summary.json: this run, done (a fresh run removes it first, and it is written last), even
  // when its last checkpoint.bin is still there.
  bool finished() const;
  // The sampler continued from checkpoint.bin (bit for bit), checked against run.json: InputError
  // naming the first of q, alpha_ij, gamma, Tb, dt, N, seed that differs; ParameterError(flag) when
  // there is no checkpoint.
  sim::Sampler resume(const std::string& flag = "resume") const;
  // Every result file (summary.json last, atomically each). Returns notes for the user
  // ("one component: no chi_table.csv").
  std::vector<std::string> write_results(const sim::SampleResult& result, const sim::Simulation& simulation,
                                         const nlohmann::json& summary) const;
  // A finished run's series and profiles, read back from timeseries.csv and profiles.csv (the
  // rest of its SampleResult is summary.json's numbers). InputError for a malformed file.
  sim::SampleResult read_series_and_profiles() const;

 private:
  RunDirectory() = default;
  std::string dir_;
  nlohmann::json record_;
  std::unique_ptr<FileLock> lock_;
};

}  // namespace granmix::workflows
