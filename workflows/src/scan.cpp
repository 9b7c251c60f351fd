#include "granmix/workflows/scan.hpp"

#include <atomic>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "granmix/core/errors.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/workflows/chi_table.hpp"
#include "granmix/workflows/point_store.hpp"

namespace granmix::workflows {
namespace {

std::uint64_t point_seed(const ScanSetup& s, const ScanPoint& p) { return s.seed + p.index; }

std::string point_key(const ScanSetup& s, const ScanPoint& p) {
  return nlohmann::json{{"run", nlohmann::json::parse(s.identity)}, {"branch", p.branch}, {"phi", p.phi},
                        {"index", p.index}, {"seed", point_seed(s, p)}, {"chi_table_format", kChiTableFormatVersion}}
      .dump();
}

}  // namespace

std::vector<ScanPoint> scan_points(const std::vector<double>& phis, const std::string& branch,
                                   std::vector<double>* without_fluid_start) {
  if (branch != "fluid" && branch != "s1" && branch != "both" && branch != "auto")
    throw ParameterError("branch", branch, "{fluid, s1, both, auto}");
  if (phis.empty()) throw ParameterError("phi", "missing", "(give --phi a,b,c or --phi-range START:STOP:COUNT)");
  for (std::size_t k = 0; k < phis.size(); ++k) {  // before any point runs: a bad one is the caller's error
    if (!(phis[k] > 0.0 && phis[k] < 1.0)) throw ParameterError("phi", phis[k], "(0, 1)");
    for (std::size_t j = 0; j < k; ++j)
      if (phis[j] == phis[k])
        throw ParameterError("phi", phis[k], "(0, 1), each once: a table holds one row per phi and branch");
  }
  auto fluid_start = [](double phi) { return phi <= sim::kMaxFluidStartAreaFraction; };
  std::vector<ScanPoint> points;
  for (double phi : phis) {
    if (branch == "fluid" || ((branch == "both" || branch == "auto") && fluid_start(phi)))
      points.push_back({points.size(), "fluid", phi});
    else if (branch == "both" && without_fluid_start)
      without_fluid_start->push_back(phi);
  }
  for (double phi : phis)
    if (branch == "s1" || branch == "both" || (branch == "auto" && !fluid_start(phi)))
      points.push_back({points.size(), "s1", phi});
  return points;
}

void ScanOptions::validate() const {
  if (ranks < 1 || rank < 0 || rank >= ranks)
    throw ParameterError("rank", std::to_string(rank) + " of " + std::to_string(ranks), "[0, ranks)");
  if (ranks_per_machine < 1) throw ParameterError("ranks-per-machine", std::to_string(ranks_per_machine), "[1, inf)");
}

ScanPointResult run_scan_point(const ScanSetup& setup, const ScanPoint& p, const sim::ProgressCallback& progress) {
  ScanPointResult r;
  try {
    StartSpec start = setup.start;
    start.kind = p.branch == "s1" ? "s1" : "fluid";
    const std::uint64_t seed = point_seed(setup, p);
    sim::Sampler sampler(sim::Simulation(setup.model, make_start(setup.model, start, p.phi, seed), seed), setup.sampling);
    r.row = chi_table_row(p.branch, sampler.run(progress));
    r.ok = true;
  } catch (const std::exception& e) {
    r.message = e.what();
  }
  return r;
}

ScanSummary run_scan(const ScanSetup& setup, const std::vector<ScanPoint>& points, const ScanOptions& options) {
  options.validate();
  setup.model.validate();
  setup.sampling.validate();
  setup.start.validate();
  // A scan's rows are chi tables for the binary theory: both species must be there.
  if (!(setup.start.small_fraction > 0 && setup.start.small_fraction < 1))
    throw ParameterError("xs", setup.start.small_fraction, "(0, 1) for a scan: its rows are chi_ij of both species");
  granmix::species_counts(setup.start.small_fraction, setup.start.N);
  const auto identity = nlohmann::json::parse(setup.identity);  // a bad identity fails here, not in a worker
  (void)identity;
  ScanSummary summary;
  summary.results.resize(points.size());
  std::optional<PointStore> store;
  // One scan per work directory: rank 0 holds the lock (the other ranks are its own).
  if (!options.work_dir.empty()) store.emplace(options.work_dir,
                  options.description.empty() ? "the scan work directory " + options.work_dir : options.description,
                  options.rank == 0);

  // This rank's points (round-robin), minus those finished by an earlier run. A store of
  // another scan is refused by every rank together (none may wait alone in a collective).
  std::vector<std::size_t> todo;
  std::string refusal;
  for (const ScanPoint& p : points) {
    if (static_cast<int>(p.index % static_cast<std::size_t>(options.ranks)) != options.rank) continue;
    try {
      if (store) {
        if (auto done = store->finished(p.index, point_key(setup, p))) {
          auto& r = summary.results.at(p.index);
          r.ok = r.resumed = true;
          r.row = nlohmann::json::parse(done->payload).value("row", "");
          ++summary.skipped;
          continue;
        }
      }
      todo.push_back(p.index);
    } catch (const std::exception& e) {
      if (refusal.empty()) refusal = e.what();
    }
  }
  const bool refused = options.any_rank_refuses ? options.any_rank_refuses(!refusal.empty()) : !refusal.empty();
  if (refused) throw InputError(refusal.empty() ? "another rank found a work directory of a different scan" : refusal);

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency() / static_cast<unsigned>(options.ranks_per_machine));
  const unsigned jobs = options.jobs ? options.jobs : std::max(1u, cores);
  std::atomic<std::size_t> next{0}, done{0}, failed{0};
  std::mutex report;
  auto worker = [&] {
    for (std::size_t k; (k = next++) < todo.size();) {
      const ScanPoint& p = points[todo[k]];
      sim::ProgressCallback within;
      if (options.on_point_progress)
        within = [&options, &report, &p](double fraction, double rate, double) {
          std::lock_guard<std::mutex> lock(report);
          try {
            options.on_point_progress(p, fraction, rate);
          } catch (...) {  // a progress report never ends a run
          }
        };
      ScanPointResult r = run_scan_point(setup, p, within);
      try {
        if (store) store->save(p.index, point_key(setup, p), {r.ok, nlohmann::json{{"row", r.row}}.dump(), r.message});
      } catch (const std::exception& e) {  // never let an exception escape a worker thread
        r.ok = false;
        r.message = std::string("result not saved: ") + e.what();
      }
      if (!r.ok) ++failed;
      std::lock_guard<std::mutex> lock(report);
      if (!r.ok && options.on_failure) options.on_failure(p, r);
      summary.results[p.index] = std::move(r);
      ++done;
      if (options.on_progress) options.on_progress({done.load(), todo.size(), failed.load(), summary.skipped});
    }
  };
  std::vector<std::thread> threads;
  const std::size_t n_threads = std::min<std::size_t>(jobs, std::max<std::size_t>(1, todo.size()));
  for (std::size_t t = 0; t < n_threads; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  summary.ran = todo.size();
  summary.failed = failed.load();
  return summary;
}

}  // namespace granmix::workflows
