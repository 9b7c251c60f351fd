#include "granmix/workflows/coexistence.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <mutex>
#include <thread>

#include "granmix/core/errors.hpp"
#include "granmix/core/model.hpp"
#include "granmix/fitting/profile_fit.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/trajectory.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/workflows/point_store.hpp"

namespace granmix::workflows {
namespace {

// Averages the profile bins that satisfy `keep` (temperatures weighted by particles).
PhaseAverage phase_from_bins(const sim::Profiles& p, double q, const std::function<bool(size_t)>& keep) {
  PhaseAverage ph;
  double phi = 0, eS = 0, eL = 0, nS = 0, nL = 0, bins = 0;
  for (size_t k = 0; k < p.x.size(); ++k) {
    if (!keep(k)) continue;
    bins += 1;
    phi += p.phi[k];
    // Number of S and L in the bin, up to a common factor: from phi and x_S.
    const double per = p.phi[k] / (p.x_S[k] * q * q + (1 - p.x_S[k]));
    nS += per * p.x_S[k], nL += per * (1 - p.x_S[k]);
    eS += per * p.x_S[k] * p.T_S[k], eL += per * (1 - p.x_S[k]) * p.T_L[k];
  }
  if (bins == 0) return ph;
  const double n = nS + nL;
  ph.present = true;
  ph.phi = phi / bins;
  ph.T_S = nS > 0 ? eS / nS : 0.0;
  ph.T_L = nL > 0 ? eL / nL : 0.0;
  ph.T = n > 0 ? (eS + eL) / n : 0.0;
  return ph;
}

}  // namespace

std::string trajectory_file(const std::string& path, int replica) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + ".r" + std::to_string(replica) + p.extension().string())).string();
}

namespace {

CoexistenceReplica run_replica(const sim::ModelParameters& m, const sim::SampleOptions& sampling,
                               const CoexistenceOptions& f, std::uint64_t seed, double a_x, double a_y, int replica,
                               const sim::ProgressCallback& progress) {
  CoexistenceReplica r;
  r.seed = seed;
  try {
    sim::SlabOptions o;
    o.N = f.N, o.area_fraction = f.phi, o.aspect = f.aspect, o.a_x = a_x, o.a_y = a_y;
    o.crystal_fraction = f.crystal_phi;
    sim::SampleOptions so = sampling;
    so.align_profiles = true;
    sim::Sampler sampler(sim::Simulation(m, sim::make_slab(m, o, m.bath_temperature, seed), seed), so);
    if (!f.trajectory.empty())
      sampler.set_frame_callback(f.trajectory_every, sim::trajectory_frame_writer(trajectory_file(f.trajectory, replica), m));
    const sim::SampleResult res = sampler.run(progress);
    r.profile = res.profiles;
    const double q = m.diameter(kSmall);
    r.crystal = phase_from_bins(r.profile, q, [&](size_t k) { return r.profile.q4[k] > f.q4_solid; });
    r.liquid = phase_from_bins(r.profile, q, [&](size_t k) { return r.profile.q4[k] < f.q4_liquid; });
    const double mid = 0.5 * (f.q4_solid + f.q4_liquid);
    for (double v : r.profile.q4) r.crystal_fraction += v > mid ? 1.0 / r.profile.q4.size() : 0.0;
    r.outcome = !r.crystal.present ? "all fluid" : !r.liquid.present ? "all crystal" : "coexistence";
    if (r.crystal.present && r.liquid.present) {
      try {
        const auto t = fitting::fit_tanh_profile(r.profile.x, r.profile.phi, {}, res.Lx);
        r.tanh_phi_liq = t.phi_liq, r.tanh_phi_sol = t.phi_sol;
        // A fit that ran off (too narrow a liquid region) is not a result.
        r.tanh_ok = t.converged() && t.phi_liq > 0 && t.phi_liq < t.phi_sol && t.phi_sol < 1;
      } catch (const std::exception&) {
        r.tanh_ok = false;
      }
    }
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

std::optional<ReplicaAverage> average(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  return ReplicaAverage{mean_and_standard_error(v), v.size()};
}

// A quantity that was not measured (its phase absent in every replica) is left out of the
// JSON, never written as null (docs/coexistence.md §5: no null, NaN or inf in any output).
// One replica has no spread to estimate an error from: the error is left out and said so (an
// error of 0 read as exact: `--replicas 1` printed "+- 0" for a difference whose truth was 0, not 1.84).
void put_average(nlohmann::json& out, const char* key, const std::optional<ReplicaAverage>& a) {
  if (!a) return;
  out[key] = {{"mean", a->value.mean}, {"replicas", a->replicas}};
  if (a->replicas >= 2) out[key]["error"] = a->value.error;
  else out[key]["error_note"] = "one replica: no error estimate (--replicas >= 2)";
}

}  // namespace

void CoexistenceOptions::validate() const {
  if (replicas < 1) throw ParameterError("replicas", std::to_string(replicas), "[1, inf)");
  require_parameter(q4_solid > 0 && q4_solid <= 1, "q4-solid", q4_solid, "(0, 1]");
  require_parameter(q4_liquid >= 0 && q4_liquid < q4_solid, "q4-liquid", q4_liquid,
                    "[0, q4-solid) = [0, " + format_number(q4_solid) + ")");
  require_parameter(phi > 0 && phi < 1, "phi", phi, "(0, 1)");
  require_parameter(crystal_phi > 0 && crystal_phi < 1, "crystal-phi", crystal_phi, "(0, 1)");
  require_parameter(a_x >= 0, "a-x", a_x, "[0, inf)");
  require_parameter(a_y >= 0, "a-y", a_y, "[0, inf)");
  if (calibrate_iterations < 1)
    throw ParameterError("calibrate-iterations", std::to_string(calibrate_iterations), "[1, inf)");
  require_parameter(strain_tolerance > 0, "strain-tolerance", strain_tolerance, "(0, inf)");
  if (trajectory_every < 1) throw ParameterError("trajectory-every", std::to_string(trajectory_every) + " snapshots", "[1, inf) snapshots");
  if (N < 2) throw ParameterError("N", static_cast<double>(N), "[2, inf)");
}

CoexistenceSummary run_coexistence(const sim::ModelParameters& model, const sim::SampleOptions& sampling,
                                   const CoexistenceOptions& f, std::uint64_t seed) {
  model.validate();
  sampling.validate();
  f.validate();
  // The stopping rule (docs/sampler.md §6a) judges the whole box's T_i and chi_ij, not the two
  // phases' profile temperatures a coexistence run reports: refused rather than misapplied.
  if (sampling.targeted())
    throw ParameterError("target-error", "given", "(none for coexist: the stopping rule judges the whole box, not the "
                                                  "phases' profiles; give --time and --replicas)");
  const Mixture mixture = model.mixture();
  CoexistenceSummary out;
  double a_x = f.a_x, a_y = f.a_y;
  if (a_x <= 0 || a_y <= 0) {
    const double a = s1_lattice_constant(mixture, f.crystal_phi);
    a_x = a_x > 0 ? a_x : a;
    a_y = a_y > 0 ? a_y : a;
  }
  std::vector<CoexistenceReplica> reps;
  const unsigned jobs = f.jobs ? f.jobs : std::max(1u, std::thread::hardware_concurrency());
  for (int iteration = 0;; ++iteration) {
    reps.assign(f.replicas, {});
    std::vector<std::thread> threads;
    std::atomic<int> next{0};
    int done = 0;
    std::mutex report;
    for (unsigned t = 0; t < std::min<unsigned>(jobs, f.replicas); ++t)
      threads.emplace_back([&] {
        for (int k; (k = next++) < f.replicas;) {
          sim::ProgressCallback within;
          if (f.on_replica_progress)
            within = [&f, &report, k](double fraction, double rate, double) {
              std::lock_guard<std::mutex> lock(report);
              try {
                f.on_replica_progress(k, fraction, rate);
              } catch (...) {  // a progress report never ends a run
              }
            };
          reps[k] = run_replica(model, sampling, f, seed + k, a_x, a_y, k, within);
          std::lock_guard<std::mutex> lock(report);
          ++done;
          if (f.on_replica) {
            try {
              f.on_replica(reps[k], done, f.replicas);
            } catch (...) {  // a progress report never ends a run
            }
          }
        }
      });
    for (auto& t : threads) t.join();
    if (!f.calibrate) break;
    // Strain: the crystal's a_y is fixed by the box (n_y cells); its a_x follows from its
    // measured density, phi_sol = (covered area of a cell) / (a_x a_y) (Eq. 29). Strain-free: a_x = a_y.
    std::vector<double> phis;
    for (const auto& r : reps)
      if (r.error.empty() && r.crystal.present) phis.push_back(r.crystal.phi);
    if (phis.empty()) throw NoSolution("calibration: no crystal left in any replica (the slab melted)");
    const double phi_sol = mean_and_standard_error(phis).mean;
    const double a_strain_free = s1_lattice_constant(mixture, phi_sol);
    const double ax_measured = a_strain_free * a_strain_free / a_y;
    const double strain = ax_measured / a_y - 1;
    out.calibration.push_back({iteration, a_y, ax_measured, strain, phi_sol});
    if (std::abs(strain) < f.strain_tolerance || iteration + 1 >= f.calibrate_iterations) break;
    a_y = a_x = a_strain_free;
  }
  std::vector<double> phi_liq, phi_sol, tphi_liq, tphi_sol, T_liq, T_sol, TS_liq, TS_sol, TL_liq, TL_sol, diff, diff_S,
      diff_L, fraction;
  int melted = 0, filled = 0;
  for (const auto& r : reps) {
    if (!r.error.empty()) {
      ++out.failed_replicas;
      continue;
    }
    if (r.outcome == "all fluid") ++melted;
    if (r.outcome == "all crystal") ++filled;
    if (r.outcome != "coexistence") continue;
    phi_liq.push_back(r.liquid.phi), phi_sol.push_back(r.crystal.phi);
    T_liq.push_back(r.liquid.T), T_sol.push_back(r.crystal.T), diff.push_back(r.crystal.T - r.liquid.T);
    TS_liq.push_back(r.liquid.T_S), TS_sol.push_back(r.crystal.T_S);
    TL_liq.push_back(r.liquid.T_L), TL_sol.push_back(r.crystal.T_L);
    diff_S.push_back(r.crystal.T_S - r.liquid.T_S), diff_L.push_back(r.crystal.T_L - r.liquid.T_L);
    fraction.push_back(r.crystal_fraction);
    if (r.tanh_ok) tphi_liq.push_back(r.tanh_phi_liq), tphi_sol.push_back(r.tanh_phi_sol);
  }
  const int good = f.replicas - out.failed_replicas;
  out.outcome = good == 0 ? "failed" : melted == good ? "all fluid" : filled == good ? "all crystal"
                                     : phi_liq.empty() ? "single phase (mixed outcomes)" : "coexistence";
  out.phi_liq = average(phi_liq), out.phi_sol = average(phi_sol);
  out.phi_liq_tanh = average(tphi_liq), out.phi_sol_tanh = average(tphi_sol);
  out.T_liquid = average(T_liq), out.T_crystal = average(T_sol);
  out.T_S_liquid = average(TS_liq), out.T_S_crystal = average(TS_sol);
  out.T_L_liquid = average(TL_liq), out.T_L_crystal = average(TL_sol);
  out.T_crystal_minus_liquid = average(diff);  // paired per replica
  out.T_S_crystal_minus_liquid = average(diff_S);
  out.T_L_crystal_minus_liquid = average(diff_L);
  out.crystal_fraction = average(fraction);
  if (diff.size() > 1)
    out.hotter = theory::hotter_phase(out.T_crystal_minus_liquid->value.mean, out.T_crystal_minus_liquid->value.error);
  out.a_x = a_x, out.a_y = a_y;
  out.replicas = std::move(reps);
  return out;
}

std::string CoexistenceSummary::to_json() const {
  nlohmann::json out;
  out["outcome"] = outcome;
  put_average(out, "phi_liq", phi_liq);
  put_average(out, "phi_sol", phi_sol);
  put_average(out, "phi_liq_tanh", phi_liq_tanh);
  put_average(out, "phi_sol_tanh", phi_sol_tanh);
  put_average(out, "T_liquid", T_liquid);
  put_average(out, "T_crystal", T_crystal);
  put_average(out, "T_S_liquid", T_S_liquid), put_average(out, "T_S_crystal", T_S_crystal);
  put_average(out, "T_L_liquid", T_L_liquid), put_average(out, "T_L_crystal", T_L_crystal);
  put_average(out, "T_crystal_minus_liquid", T_crystal_minus_liquid);
  put_average(out, "T_S_crystal_minus_liquid", T_S_crystal_minus_liquid);
  put_average(out, "T_L_crystal_minus_liquid", T_L_crystal_minus_liquid);
  put_average(out, "crystal_fraction", crystal_fraction);
  if (!hotter.empty()) out["hotter"] = hotter;
  out["lattice"] = {{"a_x", a_x}, {"a_y", a_y}};
  if (!calibration.empty()) {
    out["calibration"] = nlohmann::json::array();
    for (const auto& c : calibration)
      out["calibration"].push_back({{"iteration", c.iteration}, {"a_y", c.a_y}, {"a_x_measured", c.a_x_measured},
                                    {"strain", c.strain}, {"phi_sol", c.phi_sol}});
  }
  nlohmann::json reps = nlohmann::json::array();
  auto put_phase = [](nlohmann::json& j, const char* key, const PhaseAverage& p) {
    if (p.present) j[key] = {{"phi", p.phi}, {"T", p.T}, {"T_S", p.T_S}, {"T_L", p.T_L}};  // absent: left out
  };
  for (const auto& r : replicas) {
    nlohmann::json j = {{"seed", r.seed}};
    if (!r.error.empty()) {
      j["error"] = r.error;
      reps.push_back(j);
      continue;
    }
    j["outcome"] = r.outcome;
    j["crystal_fraction"] = r.crystal_fraction;
    put_phase(j, "liquid", r.liquid);
    put_phase(j, "crystal", r.crystal);
    if (r.tanh_ok) j["tanh"] = {{"phi_liq", r.tanh_phi_liq}, {"phi_sol", r.tanh_phi_sol}};
    j["profile"] = {{"x", r.profile.x}, {"phi", r.profile.phi}, {"x_S", r.profile.x_S}, {"q4", r.profile.q4},
                    {"T_S", r.profile.T_S}, {"T_L", r.profile.T_L}};
    reps.push_back(j);
  }
  out["replicas"] = reps;
  return out.dump();
}

std::string CoexistenceSummary::BriefReport() const {
  std::ostringstream o;
  o << "granmix coexistence: " << outcome << " (" << replicas.size() - failed_replicas << " of " << replicas.size()
    << " replicas ran)";
  auto put = [&o](const char* name, const std::optional<ReplicaAverage>& a) {
    if (!a) return;
    o << ", " << name << " = " << a->value.mean;
    if (a->replicas >= 2) o << " +- " << a->value.error;
    else o << " (one replica: no error)";
  };
  put("phi_liq", phi_liq), put("phi_sol", phi_sol), put("T_crystal - T_liquid", T_crystal_minus_liquid);
  if (!hotter.empty()) o << ": " << hotter << (hotter == "equal within errors" ? "" : " hotter");
  return o.str();
}

// ---- the coexistence scan ----

std::vector<CoexistenceScanPoint> coexistence_scan_points(std::vector<double> alphas, const std::vector<double>& Tbs) {
  for (double a : alphas) require_parameter(a > 0 && a <= 1, "alphas", a, "(0, 1]");
  for (double T : Tbs) require_parameter(T > 0, "Tbs", T, "(0, inf)");
  if (alphas.empty()) throw ParameterError("alphas", "(none)", "(at least one value in (0, 1])");
  if (Tbs.empty()) throw ParameterError("Tbs", "(none)", "(at least one value in (0, inf))");
  if (std::find(alphas.begin(), alphas.end(), 1.0) == alphas.end()) alphas.push_back(1.0);  // the equilibrium reference
  std::vector<CoexistenceScanPoint> points;
  for (double T : Tbs)
    for (double a : alphas) points.push_back({points.size(), a, T});
  return points;
}

std::vector<CoexistenceScanResult> run_coexistence_scan(const CoexistenceScanSetup& setup,
                                                        const std::vector<CoexistenceScanPoint>& points,
                                                        const CoexistenceScanOptions& options) {
  if (options.ranks < 1 || options.rank < 0 || options.rank >= options.ranks)
    throw ParameterError("rank", std::to_string(options.rank) + " of " + std::to_string(options.ranks), "[0, ranks)");
  setup.coexistence.validate();
  const nlohmann::json identity = nlohmann::json::parse(setup.identity);
  std::optional<PointStore> store;
  if (!options.work_dir.empty())
    store.emplace(options.work_dir,
                  options.description.empty() ? "the coexistence scan work directory " + options.work_dir
                                              : options.description,
                  options.rank == 0);
  std::vector<CoexistenceScanResult> results(points.size());
  for (const CoexistenceScanPoint& p : points) {
    if (static_cast<int>(p.index % static_cast<std::size_t>(options.ranks)) != options.rank) continue;
    sim::ModelParameters model = setup.model;
    model.alpha = {p.alpha, p.alpha, p.alpha};
    model.bath_temperature = p.Tb;
    const std::uint64_t seed = setup.seed + 1000 * p.index;  // per point, independent of ranks
    const CoexistenceOptions& c = setup.coexistence;
    const std::string key = nlohmann::json{{"run", identity}, {"alpha", p.alpha}, {"Tb", p.Tb}, {"seed", seed},
                                           {"phi", c.phi}, {"replicas", c.replicas}, {"N", c.N},
                                           {"aspect", c.aspect}, {"crystal_phi", c.crystal_phi},
                                           {"a_x", c.a_x}, {"a_y", c.a_y}, {"q4_solid", c.q4_solid},
                                           {"q4_liquid", c.q4_liquid}, {"calibrate", c.calibrate}}
                                .dump();
    CoexistenceScanResult& r = results[p.index];
    if (store)
      if (auto done = store->finished(p.index, key)) {
        r.resumed = true;
        r.json = done->payload;
      }
    if (r.json.empty()) {
      try {
        r.json = run_coexistence(model, setup.sampling, c, seed).to_json();
      } catch (const std::exception& e) {
        r.json = nlohmann::json{{"outcome", "failed"}, {"error", e.what()}}.dump();
      }
    }
    r.outcome = nlohmann::json::parse(r.json).value("outcome", std::string("failed"));
    if (store && !r.resumed) store->save(p.index, key, {r.outcome != "failed", r.json, ""});
    if (options.on_point) options.on_point(p, r);
  }
  return results;
}

std::string coexistence_scan_header() {
  return "alpha,Tb,outcome,phi_liq,phi_liq_err,phi_sol,phi_sol_err,phi_liq_tanh,phi_liq_tanh_err,phi_sol_tanh,"
         "phi_sol_tanh_err,T_liq,T_liq_err,T_sol,T_sol_err,T_S_liq,T_S_liq_err,T_S_sol,T_S_sol_err,T_L_liq,T_L_liq_err,"
         "T_L_sol,T_L_sol_err,T_sol_minus_liq,T_sol_minus_liq_err\n";
}

std::string coexistence_scan_row(const CoexistenceScanPoint& p, const std::string& json) {
  const nlohmann::json j = nlohmann::json::parse(json);
  auto v = [&](const char* key, const char* part) {
    const auto& x = j.value(key, nlohmann::json());
    return x.is_object() && x.contains(part) ? fmt::format("{}", x.value(part, 0.0)) : std::string("");
  };
  std::string row = fmt::format("{},{},{}", p.alpha, p.Tb, j.value("outcome", std::string("failed")));
  for (const char* key : {"phi_liq", "phi_sol", "phi_liq_tanh", "phi_sol_tanh", "T_liquid", "T_crystal", "T_S_liquid",
                          "T_S_crystal", "T_L_liquid", "T_L_crystal", "T_crystal_minus_liquid"})
    row += fmt::format(",{},{}", v(key, "mean"), v(key, "error"));
  row += '\n';
  return row;
}

}  // namespace granmix::workflows
