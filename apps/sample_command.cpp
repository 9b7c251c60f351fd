// `granmix sample`: run the embedded EDMD sampler at one state point and report
// T_i, chi_ij (two routes), Z, order parameters with block-averaging errors.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/sampler.hpp"
#include "granmix/theory/errors.hpp"
#include "granmix/theory/version.hpp"

namespace granmix::cli {
namespace {

namespace fs = std::filesystem;

struct SampleFlags {
  ModelFlags model;
  std::size_t N = 4000;
  double phi = 0.5;
  std::string init = "fluid";
  double aspect = 1.0;
  double dt = 0.01;
  double time = 20.0;
  double equilibrate = 5.0;
  double sample_interval = 0.1;
  int blocks = 10;
  std::uint64_t seed = 1;
  std::string out;
  double checkpoint_every = 0.0;
  std::string resume;
  std::string format = "json";
  double rc = 1.25;
  double profile_bin = 2.2;
  double elastic_threshold = 1e-7;
  double a_x = 0.0, a_y = 0.0;
  bool validate = false;
};

sim::ModelParameters sim_model(const SampleFlags& f) {
  f.model.mixture();  // same validation and messages as predict
  const theory::Restitution r = f.model.restitution();
  sim::ModelParameters m;
  m.size_ratio = f.model.q;
  m.mass_ratio = f.model.mass_ratio;
  m.sigma_LS = f.model.sigma_ls;
  m.additive = f.model.additive;
  m.alpha = {r.SS, r.LS, r.LL};
  m.gamma = f.model.gamma;
  m.bath_temperature = f.model.Tb;
  m.bath_interval = f.dt;
  m.elastic_threshold = f.elastic_threshold;
  if (f.model.driving != "langevin")
    throw ParameterError("driving", f.model.driving, "{langevin} for the sampler");
  m.validate();
  return m;
}

sim::Configuration initial_configuration(const SampleFlags& f, const sim::ModelParameters& m) {
  if (f.N < 2) throw ParameterError("N", static_cast<double>(f.N), "[2, inf)");
  if (f.init == "fluid" || f.init == "hex-patches") {
    sim::FluidOptions o;
    o.N = f.N;
    o.small_fraction = f.model.xs;
    o.area_fraction = f.phi;
    o.aspect = f.aspect;
    return f.init == "fluid" ? sim::make_fluid(m, o, f.model.Tb, f.seed) : sim::make_hex_patches(m, o, f.model.Tb, f.seed);
  }
  if (f.init == "s1") {
    if (f.model.xs != 0.5) throw ParameterError("xs", f.model.xs, "{0.5} for --init s1 (one S per L)");
    sim::LatticeOptions o;
    o.N = f.N;
    o.area_fraction = f.phi;
    o.aspect = f.aspect;
    return sim::make_s1_crystal(m, o, f.model.Tb, f.seed);
  }
  if (f.init == "slab") {
    if (f.model.xs != 0.5) throw ParameterError("xs", f.model.xs, "{0.5} for --init slab (one S per L)");
    sim::SlabOptions o;
    o.N = f.N;
    o.area_fraction = f.phi;
    o.aspect = f.aspect;
    o.a_x = f.a_x;
    o.a_y = f.a_y;
    return sim::make_slab(m, o, f.model.Tb, f.seed);
  }
  if (fs::exists(f.init)) return sim::read_xyz(f.init, m);
  throw ParameterError("init", f.init, "{fluid, s1, hex-patches, slab} or an existing extended-XYZ file");
}

nlohmann::json estimate_pair(nlohmann::json& j, const std::string& key, const sim::Estimate& e) {
  j[key] = e.mean;
  j[key + "_err"] = e.error;
  return j;
}

void write_text(const fs::path& path, const std::string& text) { write_output(path.string(), text); }

int run_sample(SampleFlags f) {
  if (f.format != "json" && f.format != "table") throw ParameterError("format", f.format, "{json, table}");
  nlohmann::json run_record;
  std::optional<sim::Sampler> sampler;
  fs::path out_dir;
  if (!f.resume.empty()) {
    out_dir = f.resume;
    const fs::path ckpt = out_dir / "checkpoint.bin";
    if (!fs::exists(ckpt)) throw ParameterError("resume", f.resume, "(a directory holding checkpoint.bin from --out)");
    std::ifstream in(out_dir / "run.json");
    if (!in) throw ParameterError("resume", f.resume, "(a directory holding run.json from --out)");
    in >> run_record;
    sampler.emplace(sim::Sampler::resume(ckpt.string()));
    f.format = run_record.value("format", f.format);
  } else {
    const sim::ModelParameters m = sim_model(f);
    if (!(f.time > 0)) throw ParameterError("time", f.time, "(0, inf)");
    if (!(f.equilibrate >= 0)) throw ParameterError("equilibrate", f.equilibrate, "[0, inf)");
    if (!(f.checkpoint_every >= 0)) throw ParameterError("checkpoint-every", f.checkpoint_every, "[0, inf)");
    if (f.checkpoint_every > 0 && f.out.empty()) throw ParameterError("checkpoint-every", f.checkpoint_every, "(needs --out DIR)");
    if (!(f.rc > 0)) throw ParameterError("rc", f.rc, "(0, inf)");
    if (!f.out.empty()) {
      out_dir = f.out;
      fs::create_directories(out_dir);
    }
    sim::Configuration initial = initial_configuration(f, m);
    sim::Simulation simulation(m, initial, f.seed);
    sim::SampleOptions o;
    o.equilibrate = f.equilibrate;
    o.time = f.time;
    o.sample_interval = std::min(f.sample_interval, f.time);
    o.blocks = f.blocks;
    o.checkpoint_every = f.checkpoint_every;
    if (!out_dir.empty()) o.checkpoint_path = (out_dir / "checkpoint.bin").string();
    o.order_cutoff = f.rc;
    o.profile_bin = f.profile_bin;
    std::string why;
    if (!o.IsValid(&why)) throw ParameterError(why.substr(0, why.find(' ')), why, "(see granmix sample --help)");
    nlohmann::json parameters = f.model.to_json();
    parameters.update({{"N", f.N}, {"phi_requested", f.phi}, {"init", f.init}, {"aspect", f.aspect}, {"dt", f.dt},
                       {"time", f.time}, {"equilibrate", f.equilibrate}, {"sample_interval", o.sample_interval},
                       {"blocks", f.blocks}, {"seed", f.seed}, {"checkpoint_every", f.checkpoint_every},
                       {"rc", f.rc}, {"profile_bin", f.profile_bin}, {"elastic_threshold", f.elastic_threshold},
                       {"neighbour_rule", "large particles only, r < rc"}});
    run_record = {{"provenance", provenance("sample", parameters)}, {"format", f.format}, {"init", f.init}};
    if (!out_dir.empty()) write_text(out_dir / "run.json", run_record.dump(2) + "\n");
    sampler.emplace(std::move(simulation), o);
  }

  const bool tty = ::isatty(2);
  auto progress = [tty](double done, double rate, double eta) {
    if (!tty) return;
    std::cerr << fmt::format("\r{:5.1f}%  {:.3g} collisions/s  ETA {:.0f} s   ", 100 * done, rate, eta) << std::flush;
  };
  const sim::SampleResult r = sampler->run(progress);
  if (tty) std::cerr << '\n';
  if (f.validate) sampler->simulation().check_no_overlaps();

  nlohmann::json j;
  estimate_pair(j, "T_S", r.T_S);
  estimate_pair(j, "T_L", r.T_L);
  estimate_pair(j, "T", r.T);
  const char* pairs[3] = {"SS", "LS", "LL"};
  for (int p = 0; p < 3; ++p) {
    estimate_pair(j, std::string("chi_") + pairs[p], r.chi_contact[p]);
    estimate_pair(j, std::string("chi_") + pairs[p] + "_collision", r.chi_collision[p]);
    estimate_pair(j, std::string("chi_") + pairs[p] + "_route_difference", r.chi_difference[p]);
  }
  estimate_pair(j, "Z", r.Z);
  estimate_pair(j, "q4", r.q4);
  estimate_pair(j, "q6", r.q6);
  estimate_pair(j, "F_S1", r.F_S1);
  estimate_pair(j, "kurtosis_S", r.kurtosis[0]);
  estimate_pair(j, "kurtosis_L", r.kurtosis[1]);
  j["phi"] = r.phi;
  j["N"] = r.N;
  j["N_S"] = r.N_S;
  j["N_L"] = r.N_L;
  j["Lx"] = r.Lx;
  j["Ly"] = r.Ly;
  j["collisions"] = r.collisions;
  j["guarded_elastic_collisions"] = r.guarded_elastic;
  j["collisions_per_second"] = r.collisions_per_second;
  j["production_wall_seconds"] = r.wall_seconds;
  j["blocks"] = r.blocks;
  j["samples_per_block"] = r.samples_per_block;
  j["provenance"] = run_record["provenance"];
  const std::string branch = run_record.value("init", std::string("fluid")) == "s1" ? "s1" : "fluid";

  // chi_ij as a row of the table `granmix predict --chi-table` reads.
  std::ostringstream chi_row;
  chi_row << "branch,phi,T_S,T_S_err,T_L,T_L_err,T,T_err,chi_SS,chi_SS_err,chi_LS,chi_LS_err,chi_LL,chi_LL_err,q4,q4_err,F_S1,F_S1_err\n";
  // phi to 12 digits: the box area carries round-off in the last digits.
  chi_row << fmt::format("{},{:.12g},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", branch, r.phi, r.T_S.mean, r.T_S.error,
                         r.T_L.mean, r.T_L.error, r.T.mean, r.T.error, r.chi_collision[0].mean, r.chi_collision[0].error,
                         r.chi_collision[1].mean, r.chi_collision[1].error, r.chi_collision[2].mean,
                         r.chi_collision[2].error, r.q4.mean, r.q4.error, r.F_S1.mean, r.F_S1.error);
  if (!out_dir.empty()) {
    write_text(out_dir / "summary.json", j.dump(2) + "\n");
    write_text(out_dir / "chi_table.csv", chi_row.str());
    std::ostringstream ts;
    ts << "t,T_S,T_L,T,q4,F_S1\n";
    for (const auto& row : r.series) ts << fmt::format("{},{},{},{},{},{}\n", row.t, row.T_S, row.T_L, row.T, row.q4, row.F_S1);
    write_text(out_dir / "timeseries.csv", ts.str());
    std::ostringstream pr;
    pr << "x,phi,x_S,q4,T_S,T_L\n";
    for (size_t k = 0; k < r.profiles.x.size(); ++k)
      pr << fmt::format("{},{},{},{},{},{}\n", r.profiles.x[k], r.profiles.phi[k], r.profiles.x_S[k], r.profiles.q4[k],
                        r.profiles.T_S[k], r.profiles.T_L[k]);
    write_text(out_dir / "profiles.csv", pr.str());
    sim::write_xyz((out_dir / "final.xyz").string(), sampler->simulation().configuration(), sampler->simulation().model());
  }
  if (f.format == "json") {
    write_output("", j.dump(2) + "\n");
  } else {
    std::ostringstream t;
    t << fmt::format("# granmix {} ({}) sample: N={} phi={:.4f} seed={}\n", granmix::version(), granmix::git_revision(),
                     r.N, r.phi, run_record["provenance"]["parameters"].value("seed", 0));
    auto line = [&](const char* name, const sim::Estimate& e) { t << fmt::format("{:>22} {:>14.6g} +- {:.2g}\n", name, e.mean, e.error); };
    line("T_S", r.T_S), line("T_L", r.T_L), line("T", r.T);
    for (int p = 0; p < 3; ++p) {
      line((std::string("chi_") + pairs[p] + " (contact)").c_str(), r.chi_contact[p]);
      line((std::string("chi_") + pairs[p] + " (collision)").c_str(), r.chi_collision[p]);
    }
    line("Z", r.Z), line("q4", r.q4), line("q6", r.q6), line("F_S1", r.F_S1);
    t << fmt::format("{:>22} {:>14}\n{:>22} {:>14.4g}\n", "collisions", r.collisions, "collisions/s", r.collisions_per_second);
    write_output("", t.str());
  }
  return kExitOk;
}

}  // namespace

void register_sample(CLI::App& app, std::function<void(int)> set_exit) {
  auto f = std::make_shared<SampleFlags>();
  CLI::App* sub = app.add_subcommand("sample", "run the embedded event-driven MD sampler at one state point");
  // Expanded into flags before parsing (expand_config_files); declared for --help.
  sub->add_option("--config", "TOML file whose keys are these flags without dashes (phi = 0.8); flags win");
  f->model.add_to(*sub);
  sub->add_option("--N", f->N, "number of disks, >= 2")->capture_default_str();
  sub->add_option("--phi", f->phi, "area fraction")->capture_default_str();
  sub->add_option("--init", f->init, "fluid | s1 | hex-patches | slab | FILE.xyz")->capture_default_str();
  sub->add_option("--aspect", f->aspect, "box aspect ratio Lx/Ly")->capture_default_str();
  sub->add_option("--dt", f->dt, "interval of the Ornstein-Uhlenbeck bath kicks")->capture_default_str();
  sub->add_option("--time", f->time, "production time (after equilibration)")->capture_default_str();
  sub->add_option("--equilibrate", f->equilibrate, "equilibration time")->capture_default_str();
  sub->add_option("--sample-interval", f->sample_interval, "time between snapshots")->capture_default_str();
  sub->add_option("--blocks", f->blocks, "blocks for block-averaged errors, >= 2")->capture_default_str();
  sub->add_option("--seed", f->seed, "random seed (same seed, same trajectory)")->capture_default_str();
  sub->add_option("--out", f->out, "output directory: summary.json, timeseries.csv, profiles.csv, chi_table.csv, final.xyz, checkpoint.bin");
  sub->add_option("--checkpoint-every", f->checkpoint_every, "simulation time between checkpoints (0: none)")->capture_default_str();
  sub->add_option("--resume", f->resume, "continue the run checkpointed in this --out directory");
  sub->add_option("--format", f->format, "json | table")->capture_default_str();
  sub->add_option("--rc", f->rc, "neighbour cutoff for q4, q6 (large disks only), in sigma_L")->capture_default_str();
  sub->add_option("--profile-bin", f->profile_bin, "bin width of the x-profiles")->capture_default_str();
  sub->add_option("--elastic-threshold", f->elastic_threshold, "inelastic-collapse guard (units of sqrt(T_b/m_L))")->capture_default_str();
  sub->add_option("--a-x", f->a_x, "slab lattice constant along x (0: from the crystal density 0.86)");
  sub->add_option("--a-y", f->a_y, "slab lattice constant along y (0: from the crystal density 0.86)");
  sub->add_flag("--validate", f->validate, "check every pair for overlaps at the end");
  sub->callback([f, set_exit] { set_exit(run_guarded("sample", [&] { return run_sample(*f); })); });
}

}  // namespace granmix::cli
