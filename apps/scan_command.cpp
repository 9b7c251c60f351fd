// `granmix scan`: flags, MPI and the table around granmix::workflows::run_scan (the
// sampler over a phi grid on the fluid and/or S1 branch, points in parallel on threads,
// resumable through the work directory).
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>
#include <sstream>

#ifdef GRANMIX_HAVE_MPI
#include <mpi.h>
#endif

#include "commands.hpp"
#include "common.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/workflows/scan.hpp"
#include "sampling.hpp"

namespace granmix::cli {
namespace {

struct ScanFlags {
  RunFlags run;
  std::string phi_range;
  std::string phi_list;
  std::string branch = "auto";
  std::string out = "scan.csv";
  std::string work;
  unsigned jobs = 0;
};

int run_scan(ScanFlags f) {
  f.run.apply_caps("scan");
  workflows::ScanSetup setup;
  setup.model = f.run.sim_model();  // validates everything before starting
  setup.sampling = f.run.sample_options();
  setup.start = f.run.start("fluid");
  setup.seed = f.run.seed;
  setup.identity = f.run.to_json().dump();
  std::vector<double> phis;
  if (!f.phi_range.empty() && !f.phi_list.empty()) throw ParameterError("phi", "both --phi and --phi-range", "one of them");
  if (!f.phi_range.empty()) phis = parse_range("phi-range", f.phi_range);
  else if (!f.phi_list.empty()) {
    std::string item;
    std::istringstream in(f.phi_list);
    while (std::getline(in, item, ',')) phis.push_back(parse_list("phi", item, 1)[0]);
  }
  std::vector<double> without_fluid;
  const std::vector<workflows::ScanPoint> points = workflows::scan_points(phis, f.branch, &without_fluid);
  if (!without_fluid.empty()) {
    std::string list;
    for (double phi : without_fluid) list += (list.empty() ? "" : ", ") + format_number(phi);
    std::cerr << "scan: note: --branch both: no fluid start above phi = "
              << format_number(sim::kMaxFluidStartAreaFraction) << " (random close packing): phi = " << list
              << " run on the S1 branch only\n";
  }

  workflows::ScanOptions options;
  options.jobs = f.jobs;
  options.work_dir = f.work.empty() ? f.out + ".points" : f.work;
  options.description = "the scan output " + f.out;
#ifdef GRANMIX_HAVE_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) {
    MPI_Comm_rank(MPI_COMM_WORLD, &options.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &options.ranks);
  }
  if (options.ranks > 1) {
    MPI_Comm local;  // ranks sharing this machine's cores
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, options.rank, MPI_INFO_NULL, &local);
    MPI_Comm_size(local, &options.ranks_per_machine);
    MPI_Comm_free(&local);
    options.any_rank_refuses = [](bool mine) {
      int refused = mine;
      MPI_Allreduce(MPI_IN_PLACE, &refused, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
      return refused != 0;
    };
  }
#endif
  const int rank = options.rank, ranks = options.ranks;
  const bool tty = ::isatty(2);
  std::string points_line;  // the last per-point line, which the within-point report extends
  options.on_progress = [&](const workflows::ScanProgress& p) {
    points_line = fmt::format("scan{}: {}/{} points done, {} failed, {} skipped (finished earlier)",
                              ranks > 1 ? fmt::format(" rank {}", rank) : "", p.done, p.todo, p.failed, p.skipped);
    std::cerr << (tty ? "\r" + points_line + "                                        " : points_line + "\n")
              << std::flush;
  };
  // Within a point, on a terminal only (a log gets one line per point): the running point's
  // share done and its collision rate, both measured from the point's own start.
  if (tty)
    options.on_point_progress = [&](const workflows::ScanPoint& p, double fraction, double rate) {
      if (fraction >= 1.0) return;
      std::cerr << fmt::format("\r{}{}running {} phi = {}: {:4.1f}%, {:.3g} collisions/s   ", points_line,
                               points_line.empty() ? "scan: " : " | ", p.branch, format_number(p.phi), 100 * fraction,
                               rate)
                << std::flush;
    };
  options.on_failure = [&](const workflows::ScanPoint& p, const workflows::ScanPointResult& r) {
    std::cerr << (tty ? "\n" : "") << "scan: point " << p.branch << " phi = " << format_number(p.phi)
              << " failed: " << r.message << '\n';
  };
  workflows::ScanSummary summary = workflows::run_scan(setup, points, options);
  if (tty && summary.ran) std::cerr << '\n';
  auto& results = summary.results;

#ifdef GRANMIX_HAVE_MPI
  if (ranks > 1) {  // rank 0 collects every point's "1row" or "0message"
    std::vector<std::string> texts(results.size());
    for (std::size_t k = 0; k < results.size(); ++k)
      texts[k] = results[k].ok ? "1" + results[k].row : "0" + results[k].message;
    gather_indexed_on_root(texts, rank, ranks);
    if (rank != 0) return summary.failed ? kExitNoSolution : kExitOk;
    for (std::size_t k = 0; k < results.size(); ++k) {
      results[k].ok = !texts[k].empty() && texts[k][0] == '1';
      (results[k].ok ? results[k].row : results[k].message) = texts[k].empty() ? "" : texts[k].substr(1);
      if (!results[k].ok && !results[k].message.empty()) results[k].message.pop_back();  // its line end
    }
  }
#endif
  nlohmann::json parameters = f.run.to_json();
  parameters.update({{"branch", f.branch}, {"phi", phis}, {"seed_rule", "point k uses seed + k"}});
  // The table's model line leaves out the rank count: the table does not depend on it.
  std::vector<std::string> rows;
  for (const auto& r : results)
    if (r.ok) rows.push_back(r.row);
  const auto table = workflows::scan_chi_table(provenance("scan", parameters), rows);
  parameters["ranks"] = ranks;
  const std::size_t ok = rows.size(), bad = results.size() - ok, missed = table.missed_targets;
  write_output(f.out, table.text);
  write_output(f.out + ".provenance.json", checked_dump(provenance("scan", parameters), 2) + "\n");
  std::cerr << fmt::format("scan: wrote {} ({} of {} points{})\n", f.out, ok, points.size(),
                           bad ? fmt::format(", {} failed: see above or {}", bad, options.work_dir) : "");
  for (const auto& note : table.notes) std::cerr << "scan: " << note << '\n';
  return bad || missed ? kExitNoSolution : kExitOk;
}

}  // namespace

void register_scan(CLI::App& app, std::function<void(int)> set_exit) {
  auto f = std::make_shared<ScanFlags>();
  CLI::App* sub = app.add_subcommand("scan", "the sampler over a phi grid on the fluid and/or S1 branch -> chi table");
  sub->add_option("--config", "TOML file whose keys are these flags without dashes; flags win");
  f->run.add_to(*sub);
  sub->add_option("--phi-range", f->phi_range, "START:STOP:COUNT evenly spaced area fractions");
  sub->add_option("--phi", f->phi_list, "comma-separated area fractions");
  sub->add_option("--branch", f->branch, "auto (each phi once: fluid start up to 0.82, S1 start above) | fluid (disordered start) | "
                  "s1 (perfect S1 start) | both (S1 at every phi, fluid where a fluid start exists)")->capture_default_str();
  sub->add_option("--out", f->out, "the chi table (CSV) to write")->capture_default_str();
  sub->add_option("--work", f->work, "directory of per-point results (default OUT.points): resume skips finished points");
  sub->add_option("--jobs", f->jobs, "threads on this machine (default: cores / MPI ranks per machine)")->check(decimal_integer(0, 4096));
  sub->callback([f, set_exit] { set_exit(run_guarded("scan", [&] { return run_scan(*f); })); });
}

}  // namespace granmix::cli
