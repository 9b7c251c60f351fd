#include "granmix/workflows/run_directory.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <sstream>

#include "granmix/core/csv.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/workflows/chi_table.hpp"
#include "granmix/workflows/records.hpp"

namespace granmix::workflows {
namespace fs = std::filesystem;

namespace {
std::string dump(const nlohmann::json& j) { return checked_json(j, 2) + "\n"; }
std::string branch_of_record(const nlohmann::json& record) { return branch_of(record.value("init", std::string("fluid"))); }
}  // namespace

nlohmann::json run_summary(const sim::SampleResult& r, const sim::ModelParameters& model, const nlohmann::json& record) {
  nlohmann::json j = sample_summary(r, model);
  j["provenance"] = record.at("provenance");
  if (branch_of_record(record) == "s1" && r.F_S1.mean < theory::kMeltedFS1)
    // Its chi_table row says s1 (the start); predict and the fits leave such rows out.
    j["melted_warning"] = fmt::format("the S1 start melted (F_S1 = {:.3g} < {}): this is a fluid state, not the "
                                      "crystal; its chi_table.csv row is left out of s1 contact values",
                                      r.F_S1.mean, theory::kMeltedFS1);
  return j;
}

std::string run_chi_table(const sim::SampleResult& r, const nlohmann::json& record) {
  return chi_table_preamble(record.at("provenance")) + chi_table_header() + chi_table_row(branch_of_record(record), r);
}

RunDirectory::RunDirectory(RunDirectory&&) noexcept = default;
RunDirectory& RunDirectory::operator=(RunDirectory&&) noexcept = default;
RunDirectory::~RunDirectory() = default;

RunDirectory RunDirectory::create(const std::string& dir, const nlohmann::json& record) {
  RunDirectory d;
  d.dir_ = dir;
  d.record_ = record;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FileError(dir + ": cannot create the run directory (" + ec.message() + ")");
  d.lock_ = std::make_unique<FileLock>((fs::path(dir) / "lock").string(), "the run directory " + dir);
  // A fresh run must never leave an older run's checkpoint (or results) for a later resume.
  fs::remove(d.checkpoint_path());
  fs::remove(d.summary_path());
  write_file_atomically((fs::path(dir) / "run.json").string(), dump(record));
  return d;
}

RunDirectory RunDirectory::open(const std::string& dir, const std::string& flag) {
  RunDirectory d;
  d.dir_ = dir;
  if (fs::is_directory(dir))
    d.lock_ = std::make_unique<FileLock>((fs::path(dir) / "lock").string(), "the run directory " + dir);
  const fs::path run = fs::path(dir) / "run.json";
  if (!fs::is_regular_file(run)) throw ParameterError(flag, dir, "(a directory holding run.json from --out)");
  try {
    d.record_ = nlohmann::json::parse(read_file(run.string()));
    d.record_.at("provenance").at("parameters");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(run.string() + ": not a granmix run record (" + e.what() + ")");
  }
  return d;
}

std::string RunDirectory::checkpoint_path_in(const std::string& dir) { return (fs::path(dir) / "checkpoint.bin").string(); }
std::string RunDirectory::summary_path() const { return (fs::path(dir_) / "summary.json").string(); }
bool RunDirectory::finished() const { return fs::exists(summary_path()); }

sim::Sampler RunDirectory::resume(const std::string& flag) const {
  if (!fs::exists(checkpoint_path())) throw ParameterError(flag, dir_, "(a directory holding checkpoint.bin from --out)");
  sim::Sampler sampler = sim::Sampler::resume(checkpoint_path());
  // The checkpoint must be this directory's run: its model, N and seed against run.json.
  const auto& p = record_.at("provenance").at("parameters");
  const auto& m = sampler.simulation().model();
  const std::pair<const char*, double> fields[] = {
      {"q", m.size_ratio}, {"alpha_SS", m.alpha[0]}, {"alpha_LS", m.alpha[1]}, {"alpha_LL", m.alpha[2]},
      {"gamma", m.gamma}, {"Tb", m.bath_temperature}, {"dt", m.bath_interval},
      {"N", static_cast<double>(sampler.simulation().configuration().size())},
      {"seed", static_cast<double>(sampler.simulation().seed())}};
  for (auto [key, value] : fields)
    if (!p.contains(key) || !p[key].is_number() || p[key].get<double>() != value)
      throw InputError(checkpoint_path() + ": the checkpoint is not the run of " + (fs::path(dir_) / "run.json").string() +
                       " (" + key + " = " + format_number(value) + " in the checkpoint, " +
                       (p.contains(key) ? p[key].dump() : std::string("missing")) + " in run.json)");
  const std::string schedule = sim::to_string(m.kick_schedule);
  const std::string recorded = p.contains("kick_schedule") && p["kick_schedule"].is_string()
                                   ? p["kick_schedule"].get<std::string>()
                                   : std::string("staggered");  // records from before the option
  if (recorded != schedule)
    throw InputError(checkpoint_path() + ": the checkpoint is not the run of " + (fs::path(dir_) / "run.json").string() +
                     " (kick_schedule = " + schedule + " in the checkpoint, " + recorded + " in run.json)");
  return sampler;
}

std::vector<std::string> RunDirectory::write_results(const sim::SampleResult& r, const sim::Simulation& simulation,
                                                     const nlohmann::json& summary) const {
  std::vector<std::string> notes;
  const fs::path dir(dir_);
  // A chi table feeds the binary theory: a one-component run has no row for it.
  if (r.N_S > 0 && r.N_L > 0) write_file_atomically((dir / "chi_table.csv").string(), run_chi_table(r, record_));
  else notes.push_back(std::string("note: one component (x_S = ") + (r.N_S == 0 ? "0" : "1") +
                       "): no chi_table.csv (its chi_ij of the absent species do not exist)");
  std::ostringstream ts;
  ts << "t,T_S,T_L,T,q4,F_S1,T_S_time_average,T_L_time_average\n";
  for (const auto& row : r.series)
    ts << fmt::format("{},{},{},{},{},{},{},{}\n", row.t, row.T_S, row.T_L, row.T, row.q4, row.F_S1,
                      row.T_S_time_average, row.T_L_time_average);
  write_file_atomically((dir / "timeseries.csv").string(), ts.str());
  std::ostringstream pr;
  pr << "x,phi,x_S,q4,T_S,T_L\n";
  for (size_t k = 0; k < r.profiles.x.size(); ++k)
    pr << fmt::format("{},{},{},{},{},{}\n", r.profiles.x[k], r.profiles.phi[k], r.profiles.x_S[k], r.profiles.q4[k],
                      r.profiles.T_S[k], r.profiles.T_L[k]);
  write_file_atomically((dir / "profiles.csv").string(), pr.str());
  sim::write_xyz((dir / "final.xyz").string(), simulation.configuration(), simulation.model());
  // Last: summary.json's presence means every file of the run is written (a kill before it
  // leaves the checkpoint to resume from; tests/cli/kill_resume_test.sh).
  write_file_atomically(summary_path(), dump(summary));
  return notes;
}

sim::SampleResult RunDirectory::read_series_and_profiles() const {
  sim::SampleResult r;
  auto columns = [](const CsvTable& t, std::initializer_list<const char*> names) {
    std::vector<size_t> c;
    for (const char* n : names) {
      const auto k = t.column(n);
      if (!k) throw InputError(t.source() + ": no column '" + n + "'");
      c.push_back(*k);
    }
    return c;
  };
  const CsvTable ts = CsvTable::read((fs::path(dir_) / "timeseries.csv").string(), "time series");
  const auto c = columns(ts, {"t", "T_S", "T_L", "T", "q4", "F_S1", "T_S_time_average", "T_L_time_average"});
  for (const auto& row : ts.rows())
    r.series.push_back({ts.number(row, c[0]), ts.number(row, c[1]), ts.number(row, c[2]), ts.number(row, c[3]),
                        ts.number(row, c[4]), ts.number(row, c[5]), ts.number(row, c[6]), ts.number(row, c[7])});
  const CsvTable pr = CsvTable::read((fs::path(dir_) / "profiles.csv").string(), "profiles");
  const auto d = columns(pr, {"x", "phi", "x_S", "q4", "T_S", "T_L"});
  for (const auto& row : pr.rows()) {
    r.profiles.x.push_back(pr.number(row, d[0]));
    r.profiles.phi.push_back(pr.number(row, d[1]));
    r.profiles.x_S.push_back(pr.number(row, d[2]));
    r.profiles.q4.push_back(pr.number(row, d[3]));
    r.profiles.T_S.push_back(pr.number(row, d[4]));
    r.profiles.T_L.push_back(pr.number(row, d[5]));
  }
  return r;
}

}  // namespace granmix::workflows
