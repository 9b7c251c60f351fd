// `granmix scan`: the sampler over a phi grid on the fluid and/or S1 branch,
// state points in parallel on the local cores (threads) and across machines
// (MPI ranks), one chi table out. Each point's result is kept in a work
// directory, so an interrupted scan resumes and skips finished points.
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#ifdef GRANMIX_HAVE_MPI
#include <mpi.h>
#endif

#include "commands.hpp"
#include "common.hpp"
#include "granmix/core/errors.hpp"
#include "sampling.hpp"

namespace granmix::cli {
namespace {

namespace fs = std::filesystem;

struct ScanFlags {
  RunFlags run;
  std::string phi_range;
  std::string phi_list;
  std::string branch = "both";
  std::string out = "scan.csv";
  std::string work;
  unsigned jobs = 0;
};

struct Point {
  std::size_t index;  // position in the grid: fixes the seed and the row order
  std::string branch;
  double phi;
};

struct PointResult {
  bool ok = false;
  std::string row;      // chi-table row
  std::string message;  // failure reason
};

// Runs one state point; never throws (a failure is reported, the others go on).
PointResult run_point(const ScanFlags& f, const Point& p) {
  PointResult r;
  try {
    const sim::ModelParameters m = f.run.sim_model();
    const std::uint64_t seed = f.run.seed + p.index;  // independent of ranks and threads
    sim::Simulation simulation(m, initial_configuration(f.run, m, p.branch == "s1" ? "s1" : "fluid", p.phi, seed), seed);
    sim::Sampler sampler(std::move(simulation), f.run.sample_options());
    r.row = chi_table_row(p.branch, sampler.run());
    r.ok = true;
  } catch (const std::exception& e) {
    r.message = e.what();
  }
  return r;
}

nlohmann::json point_record(const ScanFlags& f, const Point& p) {
  return {{"run", f.run.to_json()}, {"branch", p.branch}, {"phi", p.phi}, {"index", p.index},
          {"seed", f.run.seed + p.index}, {"chi_table_format", kChiTableFormatVersion}};
}

fs::path point_file(const fs::path& work, const Point& p) { return work / fmt::format("point-{:05d}.json", p.index); }

// A finished point of an earlier run with the same parameters, if any.
std::optional<PointResult> finished(const fs::path& work, const ScanFlags& f, const Point& p) {
  std::ifstream in(point_file(work, p));
  if (!in) return std::nullopt;
  nlohmann::json j;
  try {
    in >> j;
  } catch (...) {
    return std::nullopt;  // a torn file cannot exist (atomic writes), but never trust it
  }
  if (j.value("parameters", nlohmann::json()) != point_record(f, p))
    throw InputError(point_file(work, p).string() + ": holds a point of a different scan (other parameters); "
                     "remove " + work.string() + " or choose another --out");
  if (!j.value("ok", false)) return std::nullopt;  // failed before: run again
  PointResult r;
  r.ok = true;
  r.row = j.value("row", "");
  return r;
}

void save_point(const fs::path& work, const ScanFlags& f, const Point& p, const PointResult& r) {
  const nlohmann::json j = {{"parameters", point_record(f, p)}, {"ok", r.ok}, {"row", r.row}, {"message", r.message}};
  write_output(point_file(work, p).string(), checked_dump(j, 1) + "\n");
}

int run_scan(ScanFlags f) {
  f.run.sim_model();  // validate everything before starting
  f.run.sample_options();
  if (f.branch != "fluid" && f.branch != "s1" && f.branch != "both")
    throw ParameterError("branch", f.branch, "{fluid, s1, both}");
  std::vector<double> phis;
  if (!f.phi_range.empty() && !f.phi_list.empty()) throw ParameterError("phi", "both --phi and --phi-range", "one of them");
  if (!f.phi_range.empty()) phis = parse_range("phi-range", f.phi_range);
  else if (!f.phi_list.empty()) {
    std::string item;
    std::istringstream in(f.phi_list);
    while (std::getline(in, item, ',')) phis.push_back(parse_list("phi", item, 1)[0]);
  } else {
    throw ParameterError("phi", "missing", "(give --phi a,b,c or --phi-range START:STOP:COUNT)");
  }
  std::vector<Point> points;
  for (const char* b : {"fluid", "s1"}) {
    if (f.branch != "both" && f.branch != b) continue;
    for (double phi : phis) points.push_back({points.size(), b, phi});
  }

  int rank = 0, ranks = 1;
#ifdef GRANMIX_HAVE_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  }
#endif
  const fs::path work = f.work.empty() ? fs::path(f.out + ".points") : fs::path(f.work);
  fs::create_directories(work);
  // One scan per work directory: rank 0 holds the lock (the other ranks are its own).
  std::optional<DirectoryLock> lock;
  if (rank == 0) lock.emplace((work / "lock").string(), "the scan output " + f.out);

  // This rank's points (round-robin), minus those finished by an earlier run. A work
  // directory of another scan is refused by every rank together (no rank may leave the
  // others waiting in a collective).
  std::vector<PointResult> results(points.size());
  std::vector<std::size_t> todo;
  std::size_t skipped = 0;
  std::string refusal;
  for (const Point& p : points) {
    if (static_cast<int>(p.index % ranks) != rank) continue;
    try {
      if (auto done = finished(work, f, p)) {
        results[p.index] = *done;
        ++skipped;
      } else {
        todo.push_back(p.index);
      }
    } catch (const std::exception& e) {
      if (refusal.empty()) refusal = e.what();
    }
  }
  int refused = !refusal.empty();
#ifdef GRANMIX_HAVE_MPI
  if (ranks > 1) MPI_Allreduce(MPI_IN_PLACE, &refused, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
#endif
  if (refused) throw InputError(refusal.empty() ? "another rank found a work directory of a different scan" : refusal);
  int ranks_here = 1;  // ranks sharing this machine's cores
#ifdef GRANMIX_HAVE_MPI
  if (ranks > 1) {
    MPI_Comm local;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &local);
    MPI_Comm_size(local, &ranks_here);
    MPI_Comm_free(&local);
  }
#endif
  const unsigned jobs = f.jobs ? f.jobs : std::max(1u, std::thread::hardware_concurrency() / static_cast<unsigned>(ranks_here));
  std::atomic<std::size_t> next{0}, done{0}, failed{0};
  std::mutex io;
  const bool tty = ::isatty(2);
  auto report = [&] {
    std::lock_guard<std::mutex> lock(io);
    const std::string line = fmt::format("scan{}: {}/{} points done, {} failed, {} skipped (finished earlier)",
                                         ranks > 1 ? fmt::format(" rank {}", rank) : "", done.load(), todo.size(),
                                         failed.load(), skipped);
    std::cerr << (tty ? "\r" + line + "   " : line + "\n") << std::flush;
  };
  auto worker = [&] {
    for (std::size_t k; (k = next++) < todo.size();) {
      const Point& p = points[todo[k]];
      PointResult r = run_point(f, p);
      try {
        save_point(work, f, p, r);
      } catch (const std::exception& e) {  // never let an exception escape a worker thread
        r.ok = false;
        r.message = std::string("result not saved: ") + e.what();
      }
      if (!r.ok) {
        ++failed;
        std::lock_guard<std::mutex> lock(io);
        std::cerr << (tty ? "\n" : "") << "scan: point " << p.branch << " phi = " << format_number(p.phi)
                  << " failed: " << r.message << '\n';
      }
      results[p.index] = std::move(r);
      ++done;
      report();
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < std::min<std::size_t>(jobs, std::max<std::size_t>(1, todo.size())); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (tty) std::cerr << '\n';

#ifdef GRANMIX_HAVE_MPI
  if (ranks > 1) {
    // Every rank sends its rows to rank 0 as "index\tok\trow-or-message\n" records.
    std::string mine;
    for (const Point& p : points)
      if (static_cast<int>(p.index % ranks) == rank) {
        const auto& r = results[p.index];
        std::string text = r.ok ? r.row : r.message;
        if (!text.empty() && text.back() == '\n') text.pop_back();
        for (char& c : text)
          if (c == '\n') c = ' ';
        mine += fmt::format("{}\t{}\t{}\n", p.index, r.ok ? 1 : 0, text);
      }
    const std::string all = gather_text_on_root(mine);
    if (rank != 0) return failed ? kExitNoSolution : kExitOk;
    std::istringstream in(all);
    std::string line;
    while (std::getline(in, line)) {
      const auto a = line.find('\t'), b = line.find('\t', a + 1);
      const std::size_t index = std::stoul(line.substr(0, a));
      PointResult r;
      r.ok = line.substr(a + 1, b - a - 1) == "1";
      (r.ok ? r.row : r.message) = line.substr(b + 1) + (r.ok ? "\n" : "");
      results[index] = r;
    }
  }
#endif
  nlohmann::json parameters = f.run.to_json();
  parameters.update({{"branch", f.branch}, {"phi", phis}, {"seed_rule", "point k uses seed + k"}});
  std::size_t ok = 0, bad = 0;
  // The table's model line leaves out the rank count: the table does not depend on it.
  std::string table = chi_table_preamble(provenance("scan", parameters)) + chi_table_header();
  parameters["ranks"] = ranks;
  for (const auto& r : results) {
    if (r.ok) table += r.row, ++ok;
    else ++bad;
  }
  write_output(f.out, table);
  write_output(f.out + ".provenance.json", checked_dump(provenance("scan", parameters), 2) + "\n");
  std::cerr << fmt::format("scan: wrote {} ({} of {} points{})\n", f.out, ok, points.size(),
                           bad ? fmt::format(", {} failed: see above or {}", bad, work.string()) : "");
  return bad ? kExitNoSolution : kExitOk;
}

}  // namespace

void register_scan(CLI::App& app, std::function<void(int)> set_exit) {
  auto f = std::make_shared<ScanFlags>();
  CLI::App* sub = app.add_subcommand("scan", "the sampler over a phi grid on the fluid and/or S1 branch -> chi table");
  sub->add_option("--config", "TOML file whose keys are these flags without dashes; flags win");
  f->run.add_to(*sub);
  sub->add_option("--phi-range", f->phi_range, "START:STOP:COUNT evenly spaced area fractions");
  sub->add_option("--phi", f->phi_list, "comma-separated area fractions");
  sub->add_option("--branch", f->branch, "fluid (disordered start) | s1 (perfect S1 start) | both")->capture_default_str();
  sub->add_option("--out", f->out, "the chi table (CSV) to write")->capture_default_str();
  sub->add_option("--work", f->work, "directory of per-point results (default OUT.points): resume skips finished points");
  sub->add_option("--jobs", f->jobs, "threads on this machine (default: cores / MPI ranks per machine)")->check(decimal_integer(0, 4096));
  sub->callback([f, set_exit] { set_exit(run_guarded("scan", [&] { return run_scan(*f); })); });
}

}  // namespace granmix::cli
