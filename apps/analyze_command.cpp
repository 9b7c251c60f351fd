// `granmix analyze TRAJ...`: the sampler's snapshot observables over other people's
// trajectories (extended XYZ, LAMMPS text dumps), one table row per file (granmix::workflows::analyze_frames,
// docs/sampler.md §9).
#include <algorithm>
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/sim/trajectory.hpp"
#include "granmix/workflows/analyze.hpp"

namespace granmix::cli {
namespace {

struct AnalyzeFlags {
  std::vector<std::string> files;
  double q = 0.476;
  std::optional<double> mass_ratio, sigma_ls;
  bool additive = false;
  std::string branch = "auto";
  std::string format = "csv";
  std::string output;
  workflows::AnalyzeOptions options;
  std::size_t skip = 0;
  workflows::TrajectoryInput input;  // --input-format, --species, --timestep, --h5md-group
  std::string profile_file, rdf_file; // --profile, --rdf outputs (one trajectory)
  double profile_bin = 2.2, rdf_max = 5.0;
};

int run_analyze(AnalyzeFlags f) {
  if (f.files.empty()) throw ParameterError("files", "(none)", "one or more extended-XYZ trajectories");
  if (f.branch != "auto" && f.branch != "fluid" && f.branch != "s1")
    throw ParameterError("branch", f.branch, "{auto, fluid, s1}");
  if (f.format != "csv" && f.format != "json" && f.format != "table") throw ParameterError("format", f.format, "{csv, json, table}");
  sim::ModelParameters m;
  m.size_ratio = f.q, m.mass_ratio = f.mass_ratio, m.sigma_LS = f.sigma_ls, m.additive = f.additive;
  m.validate();
  f.options.skip = f.skip;
  if (!f.profile_file.empty()) f.options.profile_bin = f.profile_bin;
  if (!f.rdf_file.empty()) f.options.rdf_max = f.rdf_max;
  if ((!f.profile_file.empty() || !f.rdf_file.empty()) && f.files.size() != 1)
    throw ParameterError(!f.profile_file.empty() ? "profile" : "rdf", std::to_string(f.files.size()) + " trajectories",
                         "one trajectory (one profile or g(r) table per run of analyze)");
  f.options.validate();
  nlohmann::json parameters = {{"files", f.files}, {"input_format", f.input.format}, {"species", f.input.species}, {"h5md_group", f.input.h5md_group},
                               {"timestep", f.input.timestep}, {"q", f.q}, {"branch", f.branch},
                               {"blocks", f.options.blocks}, {"skip", f.skip}, {"rc", f.options.rc},
                               {"additive", f.additive}};
  if (f.mass_ratio) parameters["mass_ratio"] = *f.mass_ratio;
  if (f.sigma_ls) parameters["sigma_LS"] = *f.sigma_ls;
  parameters["sigma_LS_used"] = m.contact_distance(kSmall, kLarge);
  std::vector<std::pair<std::string, workflows::TrajectoryAnalysis>> analysed;  // (branch, analysis) per file
  for (const auto& file : f.files) {
    const workflows::TrajectoryAnalysis a = workflows::analyze_trajectory(file, m, f.options, f.input);
    const std::string branch = f.branch != "auto" ? f.branch : workflows::analysis_branch(a);
    std::cerr << a.BriefReport() << " (" << file << ")\n";
    analysed.emplace_back(branch, a);
  }
  // The collision-route columns only when every file's frames carry velocities (Eq. S6).
  const bool collision_route = std::all_of(analysed.begin(), analysed.end(), [](const auto& x) { return workflows::has_collision_route(x.second); });
  if (!collision_route)
    std::cerr << "granmix analyze: note: no collision-route chi_ij (frames without velocities); the table has chi_ij_contact only\n";
  const bool pressure = std::all_of(analysed.begin(), analysed.end(), [](const auto& x) { return std::isfinite(x.second.Z.mean); });
  std::string table = "# granmix-analyze " + provenance("analyze", parameters).dump() + "\n" +
                      workflows::analysis_table_header(collision_route, pressure);
  nlohmann::json results = nlohmann::json::array();
  for (std::size_t k = 0; k < analysed.size(); ++k) {
    const auto& [branch, a] = analysed[k];
    table += workflows::analysis_table_row(branch, a, collision_route, pressure);
    nlohmann::json r = {{"file", f.files[k]}, {"branch", branch}};
    r.update(workflows::analysis_record(a));
    results.push_back(r);
  }
  if (!f.profile_file.empty()) write_output(f.profile_file, analysed.front().second.profiles.x.empty() ? "" : workflows::profile_table(analysed.front().second));
  if (!f.rdf_file.empty()) write_output(f.rdf_file, workflows::rdf_table(analysed.front().second));
  if (f.format == "csv") write_output(f.output, table);
  else write_output(f.output, render_result({{"results", results}, {"provenance", provenance("analyze", parameters)}}, f.format, "analyze"));
  return kExitOk;
}

}  // namespace

void register_analyze(CLI::App& app, std::function<void(int)> set_exit) {
  auto f = std::make_shared<AnalyzeFlags>();
  CLI::App* sub = app.add_subcommand(
      "analyze", "T_i, chi_ij (collision route, from velocities), chi_ij_contact, q4, q6, F_S1, kurtosis with errors from trajectories -> table");
  sub->add_option("files", f->files, "extended-XYZ trajectories (one state point each)")->required();
  sub->add_option("--q", f->q, "size ratio sigma_S/sigma_L of the trajectory's disks")->capture_default_str();
  sub->add_option("--mass-ratio", f->mass_ratio, "m_S/m_L (default q^2)");
  sub->add_option("--sigma-ls", f->sigma_ls, "S-L contact distance (default sqrt(q))");
  sub->add_flag("--additive", f->additive, "sigma_LS = (1 + q)/2");
  sub->add_option("--blocks", f->options.blocks, "blocks of frames for the errors, >= 2")->capture_default_str()->check(decimal_integer(2, 1000000));
  sub->add_option("--skip", f->skip, "frames dropped at the start (equilibration)")->capture_default_str()->check(decimal_integer(0, 1000000000));
  sub->add_option("--rc", f->options.rc, "q4, q6 neighbour cutoff (large disks), in sigma_L")->capture_default_str();
  sub->add_option("--branch", f->branch, "auto (s1 if F_S1 >= 0.5) | fluid | s1: the table's branch column")->capture_default_str();
  sub->add_option("--format", f->format, "csv (a table fit temperature reads) | json | table")->capture_default_str();
  sub->add_option("--input-format", f->input.format, "auto (.xyz/.extxyz: extended XYZ; .dump/.lammpstrj: LAMMPS; .gsd: GSD; .h5md/.h5: H5MD) | xyz | lammps | gsd | h5md")->capture_default_str();
  sub->add_option("--h5md-group", f->input.h5md_group, "H5MD: the group under /particles to read (default: the only one)");
  sub->add_option("--species", f->input.species, "LAMMPS atom types, H5MD integer species (default 1=S,2=L) or GSD type names (default S, L) to species, TYPE=S|L pairs")->capture_default_str();
  sub->add_option("--timestep", f->input.timestep, "LAMMPS/GSD: time per step, for frames without ITEM: TIME (LAMMPS) or log/time (GSD)")->capture_default_str();
  sub->add_option("--profile", f->profile_file, "write phi(x), x_S(x), q4(x), T_S(x), T_L(x) averaged over the frames here (CSV; one trajectory)");
  sub->add_option("--profile-bin", f->profile_bin, "profile bin width along x, in sigma_L (the actual width divides Lx)")->capture_default_str();
  sub->add_option("--rdf", f->rdf_file, "write the partial g_ij(r) with block errors here (CSV; one trajectory)");
  sub->add_option("--rdf-max", f->rdf_max, "g_ij(r) for r below this, in sigma_L (at most half the shorter box side)")->capture_default_str();
  sub->add_option("--rdf-bin", f->options.rdf_bin, "g_ij(r) shell width, in sigma_L")->capture_default_str();
  sub->add_option("--output,-o", f->output, "write here (atomically) instead of stdout");
  sub->add_option("--config", "TOML file whose keys are these flags without dashes; flags win");
  sub->callback([f, set_exit] { set_exit(run_guarded("analyze", [&] { return run_analyze(*f); })); });
}

}  // namespace granmix::cli
