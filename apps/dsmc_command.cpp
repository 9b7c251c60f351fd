// `granmix dsmc`: DSMC of the homogeneous Boltzmann/Enskog equation of the model
// (docs/dsmc.md), the reference for the Maxwellian and Sonine theories.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/version.hpp"
#include "granmix/sim/dsmc.hpp"
#include "granmix/workflows/diagnostics.hpp"
#include "granmix/theory/contact_values.hpp"

namespace granmix::cli {
namespace {

namespace fs = std::filesystem;

struct DsmcFlags {
  ModelFlags model;
  ChiSourceFlags chi;
  double phi = 0.1;
  bool cooling = false;
  std::uint64_t N = 20000;
  double dt_factor = 0.1;
  double equilibrate = 10.0;
  double time = 50.0;
  int blocks = 20;
  int sample_every = 5;
  std::uint64_t seed = 1;
  std::string out;
  std::uint64_t checkpoint_every = 0;
  std::string resume;
  std::string format = "json";
};

int run_dsmc(const DsmcFlags& f) {
  if (f.format != "json" && f.format != "csv" && f.format != "table") throw ParameterError("format", f.format, "{json, csv, table}");
  std::optional<sim::Dsmc> engine;
  fs::path out_dir;
  std::optional<DirectoryLock> lock;
  std::string chi_description;
  if (!f.resume.empty()) {
    // Everything comes from the checkpoint; any other flag would be silently ignored, so refuse it.
    out_dir = f.resume;
    if (!fs::is_directory(out_dir)) throw ParameterError("resume", f.resume, "(a dsmc --out directory)");
    lock.emplace((out_dir / "lock").string(), "the run directory " + out_dir.string());
    engine.emplace(sim::Dsmc::resume((out_dir / "checkpoint.bin").string()));
    chi_description = "from checkpoint";
  } else {
    sim::DsmcOptions o;
    o.mixture = f.model.mixture();
    o.restitution = f.model.restitution();
    const theory::Driving d = f.model.driving_model();
    if (f.cooling) {
      for (const char* flag : {"gamma", "driving"})
        if (f.model.given(flag)) throw ParameterError(flag, "given", "(none: --cooling is free cooling without a bath)");
      o.driving = sim::DsmcDriving::cooling;
    } else {
      o.driving = d.model == DrivingModel::white_noise ? sim::DsmcDriving::white_noise : sim::DsmcDriving::langevin;
    }
    o.gamma = d.gamma;
    o.bath_temperature = d.bath_temperature;
    o.delta = d.delta;
    o.area_fraction = f.phi;
    if (f.checkpoint_every > 0 && f.out.empty())
      throw ParameterError("checkpoint-every", std::to_string(f.checkpoint_every), "(needs --out DIR)");
    // Enskog factors: the same sources as predict (default: the phase's default model at phi).
    const auto chi_model = f.chi.make_model(&chi_description, o.mixture, o.restitution);
    const theory::ContactValues chi = chi_model->evaluate(o.mixture, f.phi);
    warn_chi_caveat("dsmc", *chi_model, o.mixture, f.phi);
    o.chi = {chi.SS, chi.LS, chi.LL};
    o.particles = f.N;
    o.time_step_factor = f.dt_factor;
    o.equilibrate = f.equilibrate;
    o.time = f.time;
    o.blocks = f.blocks;
    o.sample_every = f.sample_every;
    o.seed = f.seed;
    engine.emplace(o);
    if (!f.out.empty()) {
      out_dir = f.out;
      std::error_code ec;
      fs::create_directories(out_dir, ec);
      if (ec) throw FileError(f.out + ": cannot create the run directory (" + ec.message() + ")");
      lock.emplace((out_dir / "lock").string(), "the run directory " + out_dir.string());
    }
  }
  if (!out_dir.empty() && (f.checkpoint_every > 0 || !f.resume.empty()))
    engine->set_checkpoint((out_dir / "checkpoint.bin").string(),
                           f.checkpoint_every > 0 ? f.checkpoint_every : std::max<std::uint64_t>(1, engine->total_steps() / 10));
  const sim::DsmcResult r = engine->run();

  nlohmann::json parameters = workflows::dsmc_parameters(engine->options());
  if (f.resume.empty()) f.chi.record(parameters);
  parameters["chi_source"] = chi_description;
  nlohmann::json j = workflows::dsmc_summary(r);
  j["provenance"] = provenance("dsmc", parameters);
  for (const char* key : workflows::kDiagnosticKeys)
    if (j.contains(key)) std::cerr << "granmix dsmc: warning: " << j[key].get<std::string>() << '\n';
  if (!out_dir.empty()) write_output((out_dir / "summary.json").string(), checked_dump(j, 2) + "\n");
  if (f.format == "json" || f.format == "csv") {
    write_output("", render_result(j, f.format, "dsmc"));
  } else {
    std::ostringstream t;
    t << fmt::format("# granmix {} ({}) dsmc: N={} phi={} driving={} seed={}\n", granmix::version(),
                     granmix::git_revision(), engine->options().particles, engine->options().area_fraction,
                     engine->options().delta > 0 ? "delta" : sim::to_string(engine->options().driving),
                     engine->options().seed);
    // A key the summary dropped (a species absent: x_S = 0 or 1, its "absent_species") is not 0 +- 0.
    auto line = [&](const char* name, const Estimate& e, const char* key = nullptr) {
      if (j.contains(key ? key : name)) t << fmt::format("{:>10} {:>14.6g} +- {:.2g}\n", name, e.mean, e.error);
    };
    line("T_S", r.T_S), line("T_L", r.T_L), line("T", r.T), line("T_S/T_L", r.T_ratio, "T_ratio");
    line("a2_S", r.a2_S), line("a2_L", r.a2_L);
    t << fmt::format("{:>10} {:>14}\n{:>10} {:>14.4g}\n", "collisions", r.collisions, "coll/s", r.collisions_per_second);
    write_output("", t.str());
  }
  return kExitOk;
}

}  // namespace

void register_dsmc(CLI::App& app, std::function<void(int)> set_exit) {
  auto f = std::make_shared<DsmcFlags>();
  CLI::App* sub = app.add_subcommand(
      "dsmc", "DSMC of the homogeneous Boltzmann/Enskog equation (no positions): T_i and a2_i without assuming Maxwellian velocities");
  f->model.add_to(*sub);
  f->chi.add_to(*sub);
  sub->add_option("--phi", f->phi, "area fraction (sets the number densities)")->capture_default_str();
  sub->add_flag("--cooling", f->cooling, "free cooling (no bath), energy rescaled every step: the homogeneous cooling state");
  sub->add_option("--N", f->N, "number of particles, [2, 1e8]")->capture_default_str()->check(decimal_integer(2, 100000000));
  sub->add_option("--dt-factor", f->dt_factor, "time step as a fraction of min(mean free time at T_b, 1/gamma), (0, 0.5]")
      ->capture_default_str();
  sub->add_option("--equilibrate", f->equilibrate, "time before averaging (--cooling: mean free times)")->capture_default_str();
  sub->add_option("--time", f->time, "averaging time (--cooling: mean free times)")->capture_default_str();
  sub->add_option("--blocks", f->blocks, "blocks for the standard errors, >= 2")->capture_default_str()->check(decimal_integer(2, 100000));
  sub->add_option("--sample-every", f->sample_every, "steps between snapshots")->capture_default_str()->check(decimal_integer(1, 1000000));
  sub->add_option("--seed", f->seed, "random seed (same seed, same run)")->capture_default_str()->check(decimal_integer(0, -1));
  sub->add_option("--out", f->out, "output directory: summary.json, checkpoint.bin");
  sub->add_option("--checkpoint-every", f->checkpoint_every, "steps between checkpoints (needs --out; 0: none)")
      ->capture_default_str()->check(decimal_integer(0, -1));
  sub->add_option("--resume", f->resume, "continue the run checkpointed in this --out directory (no other flags)");
  sub->add_option("--format", f->format, "json | csv (one header line, one row) | table")->capture_default_str();
  sub->callback([f, set_exit, sub] {
    if (!f->resume.empty())
      for (const CLI::Option* o : sub->get_options())
        if (o->count() > 0 && o->get_name() != "--resume" && o->get_name() != "--format" && o->get_name() != "--help")
          return set_exit(run_guarded("dsmc", [&]() -> int {
            throw ParameterError(o->get_name().substr(2), "given", "(nothing with --resume: the run continues as checkpointed)");
          }));
    set_exit(run_guarded("dsmc", [&] {
      if (f->resume.empty()) apply_run_caps("dsmc", &f->N, {{"--equilibrate", &f->equilibrate}, {"--time", &f->time}});
      return run_dsmc(*f);
    }));
  });
}

}  // namespace granmix::cli
