// `granmix coexist` and `granmix coexist-scan`: flags, MPI and output around
// granmix::workflows::run_coexistence / run_coexistence_scan (docs/coexistence.md).
#include <fmt/format.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#ifdef GRANMIX_HAVE_MPI
#include <mpi.h>
#endif

#include "commands.hpp"
#include "common.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/workflows/coexistence.hpp"
#include "sampling.hpp"

namespace granmix::cli {
namespace {

struct CoexistFlags {
  RunFlags run;
  double phi = 0.85;
  double crystal_phi = 0.86;  // lattice density of the initial slab when --a-x/--a-y are not given
  int replicas = 3;
  double q4_solid = 0.96, q4_liquid = 0.5;
  bool calibrate = false;
  int calibrate_iterations = 4;
  double strain_tolerance = 0.005;
  unsigned jobs = 0;
  std::string output;
  std::string format = "json";
  std::string trajectory;        // replica k writes FILE with ".r<k>" before the extension
  double trajectory_every = 0;   // time between frames (0: --sample-interval)
};

workflows::CoexistenceOptions coexistence_options(const CoexistFlags& f) {
  workflows::CoexistenceOptions o;
  o.phi = f.phi, o.crystal_phi = f.crystal_phi, o.a_x = f.run.a_x, o.a_y = f.run.a_y;
  o.N = f.run.N, o.aspect = f.run.aspect, o.replicas = f.replicas;
  o.q4_solid = f.q4_solid, o.q4_liquid = f.q4_liquid;
  o.calibrate = f.calibrate, o.calibrate_iterations = f.calibrate_iterations, o.strain_tolerance = f.strain_tolerance;
  o.jobs = f.jobs;
  if (!f.trajectory.empty()) {
    o.trajectory_every = workflows::trajectory_snapshots_per_frame(f.trajectory, f.trajectory_every,
                                                                   f.run.sample_options().sample_interval);
    o.trajectory = f.trajectory;
  }
  const bool tty = ::isatty(2);
  o.on_replica = [tty](const workflows::CoexistenceReplica& r, int done, int total) {
    std::cerr << (tty ? "\r" : "") << "coexist: replica " << done << "/" << total << " (seed " << r.seed
              << ") done: " << (r.error.empty() ? r.outcome : "failed: " + r.error)
              << (tty ? "                              \n" : "\n");
  };
  // Within the replicas, on a terminal only: each running replica's share done and rate.
  if (tty)
    o.on_replica_progress = [](int replica, double fraction, double rate) {
      if (fraction >= 1.0) return;
      std::cerr << fmt::format("\rcoexist: replica {} running: {:4.1f}%, {:.3g} collisions/s   ", replica + 1,
                               100 * fraction, rate)
                << std::flush;
    };
  o.validate();
  return o;
}

nlohmann::json coexist_parameters(const CoexistFlags& f) {
  nlohmann::json parameters = f.run.to_json();
  parameters.update({{"phi", f.phi}, {"crystal_phi", f.crystal_phi}, {"replicas", f.replicas}, {"q4_solid", f.q4_solid},
                     {"q4_liquid", f.q4_liquid}, {"calibrate", f.calibrate}, {"seed_rule", "replica k uses seed + k"}});
  if (!f.trajectory.empty())
    parameters.update({{"trajectory", f.trajectory}, {"trajectory_files", "replica k: " + workflows::trajectory_file(f.trajectory, 0) + " with r0 -> rk"},
                       {"trajectory_every", f.trajectory_every}});
  return parameters;
}

int run_coexist(const CoexistFlags& f) {
  const sim::ModelParameters model = f.run.sim_model();
  const sim::SampleOptions sampling = f.run.sample_options();
  const workflows::CoexistenceSummary s = workflows::run_coexistence(model, sampling, coexistence_options(f), f.run.seed);
  nlohmann::json out = nlohmann::json::parse(s.to_json());
  out["provenance"] = provenance("coexist", coexist_parameters(f));
  write_output(f.output, render_result(out, f.format, "coexist"));
  std::cerr << s.BriefReport() << '\n';
  if (s.failed_replicas) std::cerr << "granmix coexist: " << s.failed_replicas << " replica(s) failed (see \"replicas\")\n";
  return s.failed_replicas == f.replicas ? kExitNoSolution : kExitOk;
}

struct CoexistScanFlags {
  CoexistFlags point;
  std::string alphas = "0.94";
  std::string Tbs = "34.175";
  std::string out = "coexistence.csv";
  std::string work;
};

int run_coexist_scan(const CoexistScanFlags& f) {
  std::vector<double> alphas, Tbs;
  for (auto* list : {&alphas, &Tbs}) {
    const std::string& text = list == &alphas ? f.alphas : f.Tbs;
    std::string item;
    std::istringstream in(text);
    while (std::getline(in, item, ',')) list->push_back(parse_list(list == &alphas ? "alphas" : "Tbs", item, 1)[0]);
  }
  const auto points = workflows::coexistence_scan_points(alphas, Tbs);
  workflows::CoexistenceScanSetup setup;
  setup.model = f.point.run.sim_model();
  setup.sampling = f.point.run.sample_options();
  setup.coexistence = coexistence_options(f.point);
  setup.seed = f.point.run.seed;
  nlohmann::json identity = f.point.run.to_json();
  for (const char* varied : {"alpha", "alpha_ss", "alpha_ls", "alpha_ll", "Tb", "seed"}) identity.erase(varied);
  setup.identity = identity.dump();
  workflows::CoexistenceScanOptions options;
  options.work_dir = f.work.empty() ? f.out + ".points" : f.work;
  options.description = "the coexist-scan output " + f.out;
#ifdef GRANMIX_HAVE_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) MPI_Comm_rank(MPI_COMM_WORLD, &options.rank), MPI_Comm_size(MPI_COMM_WORLD, &options.ranks);
#endif
  std::vector<std::string> rows(points.size());
  int failures = 0;
  options.on_point = [&](const workflows::CoexistenceScanPoint& p, const workflows::CoexistenceScanResult& r) {
    if (r.outcome == "failed") ++failures;
    rows[p.index] = workflows::coexistence_scan_row(p, r.json);
    std::cerr << fmt::format("coexist-scan: alpha = {} T_b = {}: {}{}\n", p.alpha, p.Tb, r.outcome,
                             r.resumed ? " (finished earlier)" : "");
  };
  workflows::run_coexistence_scan(setup, points, options);
  const int rank = options.rank, ranks = options.ranks;
#ifdef GRANMIX_HAVE_MPI
  if (ranks > 1) {
    gather_indexed_on_root(rows, rank, ranks);
    if (rank != 0) return failures ? kExitNoSolution : kExitOk;
  }
#endif
  (void)rank, (void)ranks;
  std::string table = workflows::coexistence_scan_header();
  for (const auto& r : rows) table += r;
  write_output(f.out, table);
  nlohmann::json parameters = f.point.run.to_json();
  parameters.update({{"alphas", alphas}, {"Tbs", Tbs}, {"phi", f.point.phi}, {"replicas", f.point.replicas},
                     {"seed_rule", "point k: seed + 1000 k, replica r: + r"}});
  write_output(f.out + ".provenance.json", checked_dump(provenance("coexist-scan", parameters), 2) + "\n");
  std::cerr << "coexist-scan: wrote " << f.out << '\n';
  return failures ? kExitNoSolution : kExitOk;
}

}  // namespace

void add_coexist_flags(CLI::App* sub, CoexistFlags* f) {
  sub->add_option("--config", "TOML file whose keys are these flags without dashes; flags win");
  f->run.add_to(*sub);
  sub->add_option("--phi", f->phi, "global area fraction (sets the free space beside the slab)")->capture_default_str();
  sub->add_option("--crystal-phi", f->crystal_phi, "density of the initial S1 slab if --a-x/--a-y are not given")->capture_default_str();
  sub->add_option("--replicas", f->replicas, "independent runs (seeds seed, seed+1, ...)")->capture_default_str()->check(decimal_integer(1, 10000));
  sub->add_option("--q4-solid", f->q4_solid, "bins with q4 above this are crystal")->capture_default_str();
  sub->add_option("--q4-liquid", f->q4_liquid, "bins with q4 below this are liquid")->capture_default_str();
  sub->add_flag("--calibrate", f->calibrate, "iterate the lattice spacing until the crystal is strain-free (a_x = a_y)");
  sub->add_option("--calibrate-iterations", f->calibrate_iterations, "at most this many calibration runs")->capture_default_str()->check(decimal_integer(1, 1000));
  sub->add_option("--strain-tolerance", f->strain_tolerance, "|a_x/a_y - 1| accepted as strain-free")->capture_default_str();
  sub->add_option("--jobs", f->jobs, "replicas run in parallel on this many threads (default: cores)")->check(decimal_integer(0, 4096));
}

void register_coexist(CLI::App& app, std::function<void(int)> set_exit) {
  {
    auto g = std::make_shared<CoexistScanFlags>();
    g->point.run.aspect = 4.0;
    g->point.run.N = 2000;
    CLI::App* scan = app.add_subcommand("coexist-scan", "the non-equilibrium phase diagram: coexist over a grid of alpha and T_b");
    add_coexist_flags(scan, &g->point);
    scan->add_option("--alphas", g->alphas, "restitution values (alpha = 1, the equilibrium reference, is added)")->capture_default_str();
    scan->add_option("--Tbs", g->Tbs, "bath temperatures")->capture_default_str();
    scan->add_option("--out", g->out, "the phase-diagram table (CSV)")->capture_default_str();
    scan->add_option("--work", g->work, "per-point results (default OUT.points): a rerun skips finished points");
    scan->callback([g, set_exit] { set_exit(run_guarded("coexist-scan", [&] {
      g->point.run.apply_caps("coexist-scan");
      return run_coexist_scan(*g);
    })); });
  }
  auto f = std::make_shared<CoexistFlags>();
  f->run.aspect = 3.0;  // Lx = lambda Ly
  f->run.N = 2000;
  CLI::App* sub = app.add_subcommand("coexist", "direct fluid-S1 coexistence: slab start, aligned profiles, densities, temperatures");
  add_coexist_flags(sub, f.get());
  sub->add_option("--trajectory", f->trajectory, "write each replica's frames: FILE.gsd (GSD) or FILE.xyz (extended XYZ), replica k to FILE with .r<k> before the extension");
  sub->add_option("--trajectory-every", f->trajectory_every, "time between frames, a multiple of --sample-interval (default: every snapshot)");
  sub->add_option("--output,-o", f->output, "write the result here (atomically) instead of stdout");
  add_result_format(*sub, f->format);
  sub->callback([f, set_exit] { set_exit(run_guarded("coexist", [&] {
    f->run.apply_caps("coexist");
    return run_coexist(*f);
  })); });
}

}  // namespace granmix::cli
