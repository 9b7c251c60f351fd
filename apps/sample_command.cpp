// `granmix sample`: run the embedded EDMD sampler at one state point and report
// T_i, chi_ij (two routes), Z, order parameters with block-averaging errors.
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/core/files.hpp"
#include "sampling.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/trajectory.hpp"
#include "granmix/sim/sampler.hpp"
#include "granmix/workflows/diagnostics.hpp"
#include "granmix/workflows/records.hpp"
#include "granmix/workflows/run_directory.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/version.hpp"

namespace granmix::cli {
namespace {

namespace fs = std::filesystem;

struct SampleFlags {
  RunFlags run;
  double phi = 0.5;
  std::string init = "fluid";
  std::string out;
  double checkpoint_every = 0.0;
  std::string resume;
  std::string format = "json";
  bool validate = false;
  std::string trajectory;         // extended-XYZ trajectory file ("" = none)
  double trajectory_every = 0;    // time between frames (0: --sample-interval)
  bool N_given = false, phi_given = false;  // set from the command line (for --init FILE)
};

// SIGTERM / SIGINT: the sampler stops at its next snapshot, writes a checkpoint (with --out)
// and the run exits 128 + signal, resumable with --resume (docs/sampler.md §7).
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
extern "C" void request_stop(int signal) {
  g_signal.store(signal);
  g_stop.store(true);
}

int run_sample(SampleFlags f) {
  if (f.resume.empty())
    f.run.apply_caps("sample", f.init == "fluid" || f.init == "s1" || f.init == "hex-patches" || f.init == "slab");
  if (f.format != "json" && f.format != "csv" && f.format != "table") throw ParameterError("format", f.format, "{json, csv, table}");
  std::optional<workflows::RunDirectory> dir;  // with --out or --resume (one process per directory)
  std::optional<sim::Sampler> sampler;
  nlohmann::json run_record;
  if (!f.resume.empty()) {
    dir.emplace(workflows::RunDirectory::open(f.resume));
    if (dir->finished()) {
      std::cerr << "granmix sample: the run in " << f.resume << " has finished; nothing to resume (its "
                << "results: " << dir->summary_path() << ")\n";
      write_output("", read_file(dir->summary_path()));
      return kExitOk;
    }
    sampler.emplace(dir->resume());
    run_record = dir->record();
    f.format = run_record.value("format", f.format);
  } else {
    const sim::ModelParameters m = f.run.sim_model();
    if (!(f.checkpoint_every >= 0)) throw ParameterError("checkpoint-every", f.checkpoint_every, "[0, inf)");
    if (f.checkpoint_every > 0 && f.out.empty()) throw ParameterError("checkpoint-every", f.checkpoint_every, "(needs --out DIR)");
    sim::SampleOptions o = f.run.sample_options();
    o.checkpoint_every = f.checkpoint_every;
    if (!f.out.empty()) o.checkpoint_path = workflows::RunDirectory::checkpoint_path_in(f.out);
    workflows::StartSpec start = f.run.start(f.init);
    start.N_given = f.N_given, start.xs_given = f.run.model.given("xs");
    sim::Configuration initial =
        workflows::make_checked_start(m, start, !workflows::is_file_start(f.init) || f.phi_given ? std::optional<double>(f.phi) : std::nullopt,
                                      f.run.seed, "--init " + f.init);
    if (workflows::is_file_start(f.init)) {
      // The run's record (run.json, summary.json, the chi table's model line) is the file's system,
      // not the flags' defaults: predict --chi-table takes x_S from it, --resume checks N against it.
      f.run.N = initial.size();
      f.run.model.xs = static_cast<double>(initial.count(kSmall)) / static_cast<double>(initial.size());
      f.phi = initial.area_fraction(m);
    }
    sim::Simulation simulation(m, initial, f.run.seed);
    nlohmann::json parameters = f.run.to_json();
    parameters.update({{"phi_requested", f.phi}, {"init", f.init}, {"checkpoint_every", f.checkpoint_every}});
    if (!f.trajectory.empty()) {
      const double interval = o.sample_interval;
      const int k = workflows::trajectory_snapshots_per_frame(f.trajectory, f.trajectory_every, interval);
      parameters.update({{"trajectory", fs::absolute(f.trajectory).string()}, {"trajectory_every", k * interval},
                         {"trajectory_every_snapshots", k}});
    }
    const nlohmann::json record = {{"provenance", provenance("sample", parameters)}, {"format", f.format}, {"init", f.init}};
    if (!f.out.empty()) dir.emplace(workflows::RunDirectory::create(f.out, record));
    run_record = record;
    sampler.emplace(std::move(simulation), o);
  }

  // Trajectory frames (docs/sampler.md §8): production snapshots, appended as they come; a
  // resumed run first cuts the file back to the checkpoint's time, so no frame is doubled.
  const auto& p = run_record.at("provenance").at("parameters");
  if (p.contains("trajectory"))
    sampler->set_frame_callback(p["trajectory_every_snapshots"].get<int>(),
                                sim::trajectory_frame_writer(p["trajectory"].get<std::string>(), sampler->simulation().model(),
                                                             f.resume.empty() ? -1.0 : sampler->simulation().time()));
  const bool tty = ::isatty(2);
  auto progress = [tty](double done, double rate, double eta) {
    if (!tty) return;
    std::cerr << fmt::format("\r{:5.1f}%  {:.3g} collisions/s  ETA {:.0f} s   ", 100 * done, rate, eta) << std::flush;
  };
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  sampler->set_stop_flag(&g_stop);
  sim::SampleResult r;
  try {
    r = sampler->run(progress);
  } catch (const sim::SamplerInterrupted& e) {
    if (tty) std::cerr << '\n';
    std::cerr << "granmix sample: " << e.what()
              << (dir ? "; continue with: granmix sample --resume " + dir->path() : "") << '\n';
    return 128 + g_signal.load();
  }
  if (tty) std::cerr << '\n';
  nlohmann::json validation;
  if (f.validate) {
    sampler->simulation().check_no_overlaps();  // throws SimulationError naming the first overlapping pair
    const double n = static_cast<double>(r.N);
    validation = {{"overlapping_pairs", 0}, {"pairs_checked", n * (n - 1) / 2}, {"relative_tolerance", 1e-9}};
  }

  // Averages, time-series statistics, warnings (workflows/records.hpp), provenance.
  nlohmann::json j = workflows::run_summary(r, sampler->simulation().model(), run_record);
  if (f.validate) j["validation"] = validation;
  for (const char* key : workflows::kDiagnosticKeys)
    if (j.contains(key)) std::cerr << "granmix sample: warning: " << j[key].get<std::string>() << '\n';
  if (j.contains("melted_warning")) std::cerr << "granmix sample: warning: " << j["melted_warning"].get<std::string>() << '\n';
  if (dir)
    for (const auto& note : dir->write_results(r, sampler->simulation(), j)) std::cerr << "granmix sample: " << note << '\n';
  if (f.format == "json" || f.format == "csv") {
    write_output("", render_result(j, f.format, "sample"));
  } else {
    std::ostringstream t;
    t << fmt::format("# granmix {} ({}) sample: N={} phi={:.4f} seed={}{}\n", granmix::version(), granmix::git_revision(),
                     r.N, r.phi, run_record["provenance"]["parameters"].value("seed", std::uint64_t{0}),
                     j.contains("absent_species") ? " (no " + j["absent_species"].get<std::string>() + " disks)" : "");
    const char* pairs[3] = {"SS", "LS", "LL"};
    // A key the summary dropped (a species absent: x_S = 0 or 1, its "absent_species") is not 0 +- 0.
    auto line = [&](const char* name, const sim::Estimate& e) {
      if (j.contains(name)) t << fmt::format("{:>22} {:>14.6g} +- {:.2g}\n", name, e.mean, e.error);
    };
    line("T_S", r.T_S), line("T_L", r.T_L), line("T", r.T);
    for (int p = 0; p < 3; ++p) {
      line((std::string("chi_") + pairs[p]).c_str(), r.chi[p]);
      line((std::string("chi_") + pairs[p] + "_contact").c_str(), r.chi_contact[p]);
    }
    line("Z", r.Z), line("q4", r.q4), line("q6", r.q6), line("psi6", r.psi6), line("F_S1", r.F_S1);
    t << fmt::format("{:>22} {:>14}\n{:>22} {:>14.4g}\n", "collisions", r.collisions, "collisions/s", r.collisions_per_second);
    write_output("", t.str());
  }
  // A missed --target-error is a failed run, as in scan (exit 3), although every result is written:
  // a script that checks only the exit code must not take the achieved errors for the requested ones.
  return r.target.active && !r.target.reached ? kExitNoSolution : kExitOk;
}

}  // namespace

void register_sample(CLI::App& app, std::function<void(int)> set_exit) {
  auto f = std::make_shared<SampleFlags>();
  CLI::App* sub = app.add_subcommand("sample", "run the embedded event-driven MD sampler at one state point");
  // Expanded into flags before parsing (expand_config_files); declared for --help.
  sub->add_option("--config", "TOML file whose keys are these flags without dashes (phi = 0.8); flags win");
  f->run.add_to(*sub);
  sub->add_option("--phi", f->phi, "area fraction")->capture_default_str();
  sub->add_option("--init", f->init, "fluid | s1 | hex-patches | slab | FILE.xyz")->capture_default_str();
  sub->add_option("--out", f->out, "output directory: summary.json, timeseries.csv, profiles.csv, chi_table.csv, final.xyz, checkpoint.bin");
  sub->add_option("--checkpoint-every", f->checkpoint_every, "simulation time between checkpoints (0: none)")->capture_default_str();
  sub->add_option("--resume", f->resume, "continue the run checkpointed in this --out directory");
  sub->add_option("--format", f->format, "json | csv (one header line, one row) | table")->capture_default_str();
  sub->add_flag("--validate", f->validate, "check every pair for overlaps at the end");
  sub->add_option("--trajectory", f->trajectory,
                  "write production frames to this extended-XYZ (.xyz: ASE, OVITO) or GSD (.gsd: HOOMD, OVITO, freud) file; docs/sampler.md §8");
  sub->add_option("--trajectory-every", f->trajectory_every,
                  "time between frames, a multiple of --sample-interval (default: every snapshot)");
  sub->callback([f, sub, set_exit] {
    set_exit(run_guarded("sample", [&] {
      // A resumed run continues with the parameters of its run.json: other flags would be ignored.
      if (!f->resume.empty())
        for (const CLI::Option* opt : sub->get_options())
          if (opt->count() > 0 && opt->get_name() != "--resume")
            throw ParameterError(opt->get_name().substr(2), "given with --resume",
                                 "(none: a resumed run keeps the parameters in its run.json)");
      f->N_given = sub->count("--N") > 0;
      f->phi_given = sub->count("--phi") > 0;
      return run_sample(*f);
    }));
  });
}

}  // namespace granmix::cli
