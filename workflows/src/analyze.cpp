#include "granmix/workflows/analyze.hpp"

#include "granmix/sim/initial_states.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "granmix/core/errors.hpp"
#include "granmix/sim/observables.hpp"
#include "granmix/sim/trajectory.hpp"
#include "granmix/theory/contact_values.hpp"

namespace granmix::workflows {

void AnalyzeOptions::validate() const {
  if (blocks < 2) throw ParameterError("blocks", std::to_string(blocks), "[2, inf)");
  require_parameter(rc > 0, "rc", rc, "(0, inf)");
  require_parameter(contact_bin > 0 && contact_bin < 0.5, "contact-bin", contact_bin, "(0, 0.5)");
  if (contact_bins < 3) throw ParameterError("contact-bins", std::to_string(contact_bins), "[3, inf)");
  require_parameter(std::isfinite(profile_bin) && profile_bin >= 0, "profile-bin", profile_bin, "0 (no profiles) or (0, inf)");
  require_parameter(std::isfinite(rdf_max) && rdf_max >= 0, "rdf-max", rdf_max, "0 (no g(r)) or (0, min(Lx, Ly)/2]");
  require_parameter(std::isfinite(rdf_bin) && rdf_bin > 0 && (rdf_max == 0 || rdf_bin < rdf_max), "rdf-bin", rdf_bin, "(0, rdf-max)");
}

TrajectoryAnalysis analyze_frames(const std::vector<sim::Configuration>& all, const sim::ModelParameters& model,
                                  const AnalyzeOptions& o) {
  return analyze_frames(all.size(), [&all](std::size_t k) -> const sim::Configuration& { return all[k]; }, model, o);
}

TrajectoryAnalysis analyze_frames(std::size_t count, const std::function<const sim::Configuration&(std::size_t)>& frame,
                                  const sim::ModelParameters& model, const AnalyzeOptions& o) {
  o.validate();
  model.validate();
  if (count <= o.skip) throw InputError("no frames left after skipping " + std::to_string(o.skip));
  // A copy (the source may reuse its storage), read first: a streamed file's own errors (a tilted
  // box, an unmapped type) come before a complaint about the number of frames.
  const sim::Configuration first = frame(o.skip);
  sim::check_disk_sizes(first, model, "the trajectory");
  // The table is a chi table for the binary theory: a species without disks has no T_i or
  // chi_ij, and a 0 would read as a measurement (often a type map that sent every disk to one).
  if (first.count(kSmall) == 0 || first.count(kLarge) == 0)
    throw InputError("the frames hold " + std::to_string(first.size()) + " disks, all " +
                     (first.count(kSmall) == 0 ? "large (L)" : "small (S)") +
                     ": granmix analyze measures T_i and chi_ij of both species of a binary mixture; map the "
                     "trajectory's types to S and L with --species (e.g. --species A=S,B=L)");
  const std::size_t n = count - o.skip;
  if (n < static_cast<std::size_t>(o.blocks))
    throw InputError(std::to_string(n) + " frames are fewer than the " + std::to_string(o.blocks) +
                     " blocks the errors need (lower --blocks or give more frames)");
  // Frames split into equal blocks in order (the last ones absorb the remainder), as the
  // sampler splits its snapshots.
  std::vector<sim::SnapshotSums> blocks(static_cast<std::size_t>(o.blocks));
  for (auto& b : blocks) {
    b.histogram.relative_width = o.contact_bin;
    b.histogram.bins = o.contact_bins;
  }
  const double tau = sim::approach_horizon(first, model);
  std::vector<sim::ApproachCounts> approaches(static_cast<std::size_t>(o.blocks));
  for (auto& b : approaches) b.tau = tau;
  sim::ProfileAccumulator profiles;
  profiles.bin_width = o.profile_bin;
  std::vector<sim::PairDistribution> rdf(o.rdf_max > 0 ? static_cast<std::size_t>(o.blocks) : 0);
  for (auto& d : rdf) d.bin = o.rdf_bin, d.r_max = o.rdf_max;
  // Pressure per frame: the file's total, or N T / A plus its virial part.
  std::vector<double> pressure_sum(static_cast<std::size_t>(o.blocks), 0.0), temperature_sum(pressure_sum.size(), 0.0);
  bool all_pressures = true;
  const double area = first.Lx * first.Ly, particles = static_cast<double>(first.size());
  const std::size_t per = n / static_cast<std::size_t>(o.blocks);
  for (std::size_t k = 0; k < n; ++k) {
    const sim::Configuration& c = k == 0 ? first : frame(o.skip + k);
    if (c.size() != first.size() || c.species != first.species || c.Lx != first.Lx || c.Ly != first.Ly)
      throw InputError("frame " + std::to_string(o.skip + k) +
                       ": the disks or the box differ from the first analysed frame (one state point per trajectory)");
    const std::size_t block = std::min(k / per, blocks.size() - 1);
    const sim::SnapshotSums::Snapshot snap = blocks[block].add(c, model, o.rc);
    if (c.pressure) pressure_sum[block] += *c.pressure;
    else if (c.virial_pressure) pressure_sum[block] += particles * snap.T / area + *c.virial_pressure;
    else all_pressures = false;
    temperature_sum[block] += snap.T;
    if (tau > 0) approaches[block].add(c, model);
    if (o.profile_bin > 0) profiles.add(c, model, snap.order);
    if (!rdf.empty()) rdf[block].add(c);
  }
  TrajectoryAnalysis a;
  a.frames = n;
  a.N = first.size(), a.N_S = first.count(kSmall), a.N_L = first.count(kLarge);
  a.Lx = first.Lx, a.Ly = first.Ly;
  a.phi = first.area_fraction(model);
  std::vector<double> TS, TL, T, q4, q6, psi6, F, kurt[2], samples;
  std::vector<const sim::ContactHistogram*> histograms;
  for (const auto& b : blocks) {
    TS.push_back(b.sum_TS / b.samples), TL.push_back(b.sum_TL / b.samples), T.push_back(b.sum_T / b.samples);
    q4.push_back(b.sum_q4 / b.samples), q6.push_back(b.sum_q6 / b.samples), F.push_back(b.sum_F / b.samples);
    psi6.push_back(b.sum_psi6 / b.samples);
    for (int s = 0; s < 2; ++s) kurt[s].push_back(b.excess_kurtosis(s));
    histograms.push_back(&b.histogram), samples.push_back(b.samples);
  }
  a.T_S = mean_and_standard_error(TS), a.T_L = mean_and_standard_error(TL), a.T = mean_and_standard_error(T);
  a.q4 = mean_and_standard_error(q4), a.q6 = mean_and_standard_error(q6), a.F_S1 = mean_and_standard_error(F);
  a.psi6 = mean_and_standard_error(psi6);
  for (int s = 0; s < 2; ++s) a.kurtosis[s] = mean_and_standard_error(kurt[s]);
  a.chi_contact = sim::pooled_contact_values(histograms, samples, first, model, o.contact_bin, o.contact_bins);
  // Collision route: one extrapolated chi per block at the block's own temperatures.
  a.approach_horizon = tau;
  std::vector<double> chi_blocks[3];
  double overlapping = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    overlapping += approaches[b].overlapping;
    if (!(tau > 0)) continue;
    const auto chi = approaches[b].chi(first, model, blocks[b].sum_TS / blocks[b].samples, blocks[b].sum_TL / blocks[b].samples);
    for (int p = 0; p < 3; ++p) chi_blocks[p].push_back(chi[p]);
  }
  a.overlapping_pairs = overlapping / static_cast<double>(n);
  if (o.profile_bin > 0) a.profiles = profiles.result(first.Ly);
  if (all_pressures) {
    std::vector<double> Z;
    for (std::size_t b = 0; b < blocks.size(); ++b)
      if (temperature_sum[b] > 0) Z.push_back(pressure_sum[b] * area / (particles * temperature_sum[b]));
    if (Z.size() == blocks.size()) a.Z = mean_and_standard_error(Z);
  }
  if (!rdf.empty()) {
    std::vector<std::array<std::vector<double>, 3>> g;
    for (const auto& d : rdf) g.push_back(d.g(first));
    const std::size_t bins = g.front()[0].size();
    for (std::size_t k = 0; k < bins; ++k) {
      a.rdf_r.push_back((k + 0.5) * o.rdf_bin);
      for (int p = 0; p < 3; ++p) {
        std::vector<double> values;
        for (const auto& block : g) values.push_back(block[p][k]);
        a.rdf[p].push_back(mean_and_standard_error(values));
      }
    }
  }
  for (int p = 0; p < 3; ++p) {
    const bool measured = chi_blocks[p].size() == blocks.size() &&
                          std::all_of(chi_blocks[p].begin(), chi_blocks[p].end(), [](double v) { return std::isfinite(v); });
    a.chi[p] = measured ? mean_and_standard_error(chi_blocks[p])
                        : Estimate{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  }
  return a;
}

std::string TrajectoryAnalysis::BriefReport() const {
  std::ostringstream out;
  out << "granmix analyze: " << frames << " frames, N = " << N << ", phi = " << phi << ": T_S = " << T_S.mean
      << " +- " << T_S.error << ", T_L = " << T_L.mean << " +- " << T_L.error << ", q4 = " << q4.mean;
  return out.str();
}

std::string profile_table(const TrajectoryAnalysis& a) {
  std::string out = "x,phi,x_S,q4,T_S,T_L\n";
  const sim::Profiles& p = a.profiles;
  for (std::size_t k = 0; k < p.x.size(); ++k)
    out += fmt::format("{},{},{},{},{},{}\n", p.x[k], p.phi[k], p.x_S[k], p.q4[k], p.T_S[k], p.T_L[k]);
  return out;
}

std::string rdf_table(const TrajectoryAnalysis& a) {
  std::string out = "r,g_SS,g_SS_err,g_LS,g_LS_err,g_LL,g_LL_err\n";
  for (std::size_t k = 0; k < a.rdf_r.size(); ++k) {
    out += fmt::format("{}", a.rdf_r[k]);
    for (int p = 0; p < 3; ++p) out += fmt::format(",{},{}", a.rdf[p][k].mean, a.rdf[p][k].error);
    out += "\n";
  }
  return out;
}

bool has_collision_route(const TrajectoryAnalysis& a) {
  return std::all_of(a.chi.begin(), a.chi.end(), [](const Estimate& e) { return std::isfinite(e.mean) && std::isfinite(e.error); });
}

std::string analysis_table_header(bool with_collision_route, bool with_pressure) {
  return std::string("branch,phi,T_S,T_S_err,T_L,T_L_err,T,T_err,") +
         (with_collision_route ? "chi_SS,chi_SS_err,chi_LS,chi_LS_err,chi_LL,chi_LL_err," : "") +
         "chi_SS_contact,chi_SS_contact_err,chi_LS_contact,chi_LS_contact_err,chi_LL_contact,chi_LL_contact_err," +
         (with_pressure ? "Z,Z_err," : "") +
         "q4,q4_err,q6,q6_err,psi6,psi6_err,F_S1,F_S1_err,kurtosis_S,kurtosis_S_err,kurtosis_L,kurtosis_L_err,frames\n";
}

std::string analysis_table_row(const std::string& branch, const TrajectoryAnalysis& a, bool with_collision_route,
                               bool with_pressure) {
  if (with_pressure && !std::isfinite(a.Z.mean))
    throw InputError("Z was not measured (frames without a pressure): write the table without it");
  if (with_collision_route && !has_collision_route(a))
    throw InputError("the collision-route chi_ij were not measured (frames without velocities): write the table without them");
  std::string row = fmt::format("{},{:.12g}", branch, a.phi);
  auto put = [&row](const Estimate& e) { row += fmt::format(",{},{}", e.mean, e.error); };
  put(a.T_S), put(a.T_L), put(a.T);
  if (with_collision_route)
    for (const auto& e : a.chi) put(e);
  for (const auto& e : a.chi_contact) put(e);
  if (with_pressure) put(a.Z);
  put(a.q4), put(a.q6), put(a.psi6), put(a.F_S1), put(a.kurtosis[0]), put(a.kurtosis[1]);
  row += fmt::format(",{}\n", a.frames);
  return row;
}

std::string trajectory_format(const std::string& path, const std::string& requested) {
  std::string format = requested;
  if (format == "auto") {
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".xyz" || ext == ".extxyz") format = "xyz";
    else if (ext == ".dump" || ext == ".lammpstrj" || ext == ".lammps") format = "lammps";
    else if (ext == ".gsd") format = "gsd";
    else if (ext == ".h5md" || ext == ".h5") format = "h5md";
    else throw ParameterError("input-format", "auto for " + path, "{xyz, lammps, gsd, h5md}: name the format of a file with another extension");
  }
  if (format != "xyz" && format != "lammps" && format != "gsd" && format != "h5md")
    throw ParameterError("input-format", format, "{auto, xyz, lammps, gsd, h5md}");
  return format;
}

std::vector<sim::Configuration> read_trajectory(const std::string& path, const TrajectoryInput& in) {
  const std::string format = trajectory_format(path, in.format);
  if (format == "xyz") return sim::read_xyz_frames(path);
  if (format == "lammps") return sim::read_lammps_dump(path, in.species, in.timestep);
  if (format == "gsd") return sim::read_gsd_frames(path, in.species, in.timestep);
  return sim::read_h5md_frames(path, in.species, in.h5md_group);
}

TrajectoryAnalysis analyze_trajectory(const std::string& path, const sim::ModelParameters& model,
                                      const AnalyzeOptions& options, const TrajectoryInput& in) {
  try {
    if (trajectory_format(path, in.format) == "gsd") {
      sim::GsdReader reader(path, in.species, in.timestep);
      sim::Configuration buffer;
      return analyze_frames(
          static_cast<std::size_t>(reader.frames()),
          [&](std::size_t k) -> const sim::Configuration& {
            reader.read(k, buffer);
            return buffer;
          },
          model, options);
    }
    return analyze_frames(read_trajectory(path, in), model, options);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()).rfind(path, 0) == 0 ? e.what() : path + ": " + e.what());
  }
}

std::string analysis_branch(const TrajectoryAnalysis& a) { return a.F_S1.mean >= theory::kMeltedFS1 ? "s1" : "fluid"; }

}  // namespace granmix::workflows
