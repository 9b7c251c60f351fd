// `granmix coexist`: direct coexistence of the fluid and the S1 crystal (seed
// section "Direct phase coexistence"; docs/coexistence.md). An S1 slab filling the
// box in y with free space beside it in x, run to a steady state; profiles averaged
// with the slab centred; coexistence densities and the two phases' temperatures
// from the q4 criteria and from a tanh fit, over independent replicas.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#ifdef GRANMIX_HAVE_MPI
#include <mpi.h>
#endif

#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/fitting/profile_fit.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/statistics.hpp"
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
};

struct Phase {
  bool present = false;
  double phi = 0, T_S = 0, T_L = 0, T = 0;
};

struct Replica {
  std::string error;
  sim::Profiles profile;
  Phase liquid, solid;
  double crystal_fraction = 0;  // fraction of the box (bins) with q4 above the mid threshold
  double tanh_phi_liq = 0, tanh_phi_sol = 0;
  bool tanh_ok = false;
};

// Averages the profile bins that satisfy `keep` (weighted by particles for temperatures).
Phase phase_from_bins(const sim::Profiles& p, double q, double xs_total, const std::function<bool(size_t)>& keep) {
  Phase ph;
  double n = 0, phi = 0, eS = 0, eL = 0, nS = 0, nL = 0, bins = 0;
  for (size_t k = 0; k < p.x.size(); ++k) {
    if (!keep(k)) continue;
    bins += 1;
    phi += p.phi[k];
    // Number of S and L in the bin, up to a common factor: from phi and x_S.
    const double per = p.phi[k] / (p.x_S[k] * q * q + (1 - p.x_S[k]));
    nS += per * p.x_S[k], nL += per * (1 - p.x_S[k]);
    eS += per * p.x_S[k] * p.T_S[k], eL += per * (1 - p.x_S[k]) * p.T_L[k];
  }
  (void)xs_total;
  if (bins == 0) return ph;
  n = nS + nL;
  ph.present = true;
  ph.phi = phi / bins;
  ph.T_S = nS > 0 ? eS / nS : 0.0;
  ph.T_L = nL > 0 ? eL / nL : 0.0;
  ph.T = n > 0 ? (eS + eL) / n : 0.0;
  return ph;
}

Replica run_replica(const CoexistFlags& f, std::uint64_t seed, double a_x, double a_y) {
  Replica r;
  try {
    const sim::ModelParameters m = f.run.sim_model();
    sim::SlabOptions o;
    o.N = f.run.N, o.area_fraction = f.phi, o.aspect = f.run.aspect, o.a_x = a_x, o.a_y = a_y;
    o.crystal_fraction = f.crystal_phi;
    sim::SampleOptions so = f.run.sample_options();
    so.align_profiles = true;
    sim::Sampler sampler(sim::Simulation(m, sim::make_slab(m, o, f.run.model.Tb, seed), seed), so);
    const sim::SampleResult res = sampler.run();
    r.profile = res.profiles;
    const double q = m.diameter(sim::kSmall);
    r.solid = phase_from_bins(r.profile, q, f.run.model.xs, [&](size_t k) { return r.profile.q4[k] > f.q4_solid; });
    r.liquid = phase_from_bins(r.profile, q, f.run.model.xs, [&](size_t k) { return r.profile.q4[k] < f.q4_liquid; });
    const double mid = 0.5 * (f.q4_solid + f.q4_liquid);
    for (double v : r.profile.q4) r.crystal_fraction += v > mid ? 1.0 / r.profile.q4.size() : 0.0;
    if (r.solid.present && r.liquid.present) {
      try {
        const auto t = fitting::fit_tanh_profile(r.profile.x, r.profile.phi, {}, res.Lx);
        r.tanh_phi_liq = t.phi_liq, r.tanh_phi_sol = t.phi_sol;
        // A fit that ran off (too narrow a liquid region) is not a result.
        r.tanh_ok = t.converged && t.phi_liq > 0 && t.phi_liq < t.phi_sol && t.phi_sol < 1;
      } catch (const std::exception&) {
        r.tanh_ok = false;
      }
    }
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

nlohmann::json mean_err(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  const Estimate e = mean_and_standard_error(v);
  return {{"mean", e.mean}, {"error", e.error}, {"replicas", v.size()}};
}

nlohmann::json coexist_point(CoexistFlags f, int* failed_replicas);

int run_coexist(CoexistFlags f) {
  int failed = 0;
  const nlohmann::json out = coexist_point(f, &failed);
  write_output(f.output, checked_dump(out, 2) + "\n");
  if (failed) std::cerr << "granmix coexist: " << failed << " replica(s) failed (see \"replicas\")\n";
  return failed == f.replicas ? kExitNoSolution : kExitOk;
}

nlohmann::json coexist_point(CoexistFlags f, int* failed_replicas) {
  f.run.sim_model();
  f.run.sample_options();
  if (f.replicas < 1) throw ParameterError("replicas", static_cast<double>(f.replicas), "[1, inf)");
  if (!(f.q4_liquid < f.q4_solid)) throw ParameterError("q4-liquid", f.q4_liquid, "[0, q4-solid)");
  const double q = f.run.model.q;
  double a_x = f.run.a_x, a_y = f.run.a_y;
  if (a_x <= 0 || a_y <= 0) {
    const double a = std::sqrt(std::numbers::pi * (1 + q * q) / (4 * f.crystal_phi));
    a_x = a_x > 0 ? a_x : a;
    a_y = a_y > 0 ? a_y : a;
  }
  nlohmann::json calibration = nlohmann::json::array();
  std::vector<Replica> reps;
  const unsigned jobs = f.jobs ? f.jobs : std::max(1u, std::thread::hardware_concurrency());
  for (int iteration = 0;; ++iteration) {
    reps.assign(f.replicas, {});
    std::vector<std::thread> threads;
    std::atomic<int> next{0};
    for (unsigned t = 0; t < std::min<unsigned>(jobs, f.replicas); ++t)
      threads.emplace_back([&] {
        for (int k; (k = next++) < f.replicas;) reps[k] = run_replica(f, f.run.seed + k, a_x, a_y);
      });
    for (auto& t : threads) t.join();
    if (!f.calibrate) break;
    // Strain: the crystal's a_y is fixed by the box (n_y cells); its a_x follows from its
    // measured density, pi (1 + q^2) / (4 a_x a_y) = phi_sol. Strain-free means a_x = a_y.
    std::vector<double> phis;
    for (const auto& r : reps)
      if (r.error.empty() && r.solid.present) phis.push_back(r.solid.phi);
    if (phis.empty()) throw NoSolution("calibration: no crystal left in any replica (the slab melted)");
    double phi_sol = 0;
    for (double p : phis) phi_sol += p / phis.size();
    const double ax_measured = std::numbers::pi * (1 + q * q) / (4 * phi_sol * a_y);
    const double strain = ax_measured / a_y - 1;
    calibration.push_back({{"iteration", iteration}, {"a_y", a_y}, {"a_x_measured", ax_measured}, {"strain", strain},
                           {"phi_sol", phi_sol}});
    if (std::abs(strain) < f.strain_tolerance || iteration + 1 >= f.calibrate_iterations) break;
    a_y = a_x = std::sqrt(std::numbers::pi * (1 + q * q) / (4 * phi_sol));  // strain-free lattice at that density
  }
  nlohmann::json replicas = nlohmann::json::array();
  std::vector<double> phi_liq, phi_sol, tphi_liq, tphi_sol, T_liq, T_sol, TS_liq, TS_sol, TL_liq, TL_sol, diff, diff_S,
      diff_L, fraction;
  int failed = 0, melted = 0, filled = 0;
  for (size_t k = 0; k < reps.size(); ++k) {
    const auto& r = reps[k];
    nlohmann::json j = {{"seed", f.run.seed + k}};
    if (!r.error.empty()) {
      j["error"] = r.error;
      ++failed;
      replicas.push_back(j);
      continue;
    }
    std::string outcome = "coexistence";
    if (!r.solid.present) outcome = "all fluid", ++melted;
    else if (!r.liquid.present) outcome = "all crystal", ++filled;
    j["outcome"] = outcome;
    auto phase_json = [](const Phase& p) {
      return p.present ? nlohmann::json{{"phi", p.phi}, {"T", p.T}, {"T_S", p.T_S}, {"T_L", p.T_L}} : nlohmann::json(nullptr);
    };
    j["crystal_fraction"] = r.crystal_fraction;
    j["liquid"] = phase_json(r.liquid);
    j["crystal"] = phase_json(r.solid);
    if (r.tanh_ok) j["tanh"] = {{"phi_liq", r.tanh_phi_liq}, {"phi_sol", r.tanh_phi_sol}};
    j["profile"] = {{"x", r.profile.x}, {"phi", r.profile.phi}, {"x_S", r.profile.x_S}, {"q4", r.profile.q4},
                    {"T_S", r.profile.T_S}, {"T_L", r.profile.T_L}};
    replicas.push_back(j);
    if (outcome != "coexistence") continue;
    phi_liq.push_back(r.liquid.phi), phi_sol.push_back(r.solid.phi);
    T_liq.push_back(r.liquid.T), T_sol.push_back(r.solid.T), diff.push_back(r.solid.T - r.liquid.T);
    TS_liq.push_back(r.liquid.T_S), TS_sol.push_back(r.solid.T_S), TL_liq.push_back(r.liquid.T_L), TL_sol.push_back(r.solid.T_L);
    diff_S.push_back(r.solid.T_S - r.liquid.T_S), diff_L.push_back(r.solid.T_L - r.liquid.T_L);
    fraction.push_back(r.crystal_fraction);
    if (r.tanh_ok) tphi_liq.push_back(r.tanh_phi_liq), tphi_sol.push_back(r.tanh_phi_sol);
  }
  nlohmann::json out;
  const int good = f.replicas - failed;
  out["outcome"] = good == 0 ? "failed" : melted == good ? "all fluid" : filled == good ? "all crystal"
                                         : phi_liq.empty() ? "single phase (mixed outcomes)" : "coexistence";
  out["phi_liq"] = mean_err(phi_liq);
  out["phi_sol"] = mean_err(phi_sol);
  out["phi_liq_tanh"] = mean_err(tphi_liq);
  out["phi_sol_tanh"] = mean_err(tphi_sol);
  out["T_liquid"] = mean_err(T_liq);
  out["T_crystal"] = mean_err(T_sol);
  out["T_S_liquid"] = mean_err(TS_liq), out["T_S_crystal"] = mean_err(TS_sol);
  out["T_L_liquid"] = mean_err(TL_liq), out["T_L_crystal"] = mean_err(TL_sol);
  out["T_crystal_minus_liquid"] = mean_err(diff);  // paired per replica
  out["T_S_crystal_minus_liquid"] = mean_err(diff_S);
  out["T_L_crystal_minus_liquid"] = mean_err(diff_L);
  out["crystal_fraction"] = mean_err(fraction);
  if (diff.size() > 1) {
    const auto d = mean_err(diff);
    const double m = d["mean"], e = d["error"];
    out["hotter"] = theory::hotter_phase(m, e);
  }
  out["lattice"] = {{"a_x", a_x}, {"a_y", a_y}};
  if (f.calibrate) out["calibration"] = calibration;
  out["replicas"] = replicas;
  nlohmann::json parameters = f.run.to_json();
  parameters.update({{"phi", f.phi}, {"crystal_phi", f.crystal_phi}, {"replicas", f.replicas}, {"q4_solid", f.q4_solid},
                     {"q4_liquid", f.q4_liquid}, {"calibrate", f.calibrate}, {"seed_rule", "replica k uses seed + k"}});
  out["provenance"] = provenance("coexist", parameters);
  *failed_replicas = failed;
  return out;
}

struct ScanPoint {
  std::size_t index;
  double alpha, Tb;
};

std::string row_of(const ScanPoint& p, const nlohmann::json& j) {
  auto v = [&](const char* key, const char* part) {
    const auto& x = j.value(key, nlohmann::json());
    return x.is_object() ? fmt::format("{}", x.value(part, 0.0)) : std::string("");
  };
  std::string row = fmt::format("{},{},{}", p.alpha, p.Tb, j.value("outcome", std::string("failed")));
  for (const char* key : {"phi_liq", "phi_sol", "phi_liq_tanh", "phi_sol_tanh", "T_liquid", "T_crystal", "T_S_liquid",
                          "T_S_crystal", "T_L_liquid", "T_L_crystal", "T_crystal_minus_liquid"})
    row += "," + v(key, "mean") + "," + v(key, "error");
  return row + "\n";
}

const char* kScanHeader =
    "alpha,Tb,outcome,phi_liq,phi_liq_err,phi_sol,phi_sol_err,phi_liq_tanh,phi_liq_tanh_err,phi_sol_tanh,"
    "phi_sol_tanh_err,T_liq,T_liq_err,T_sol,T_sol_err,T_S_liq,T_S_liq_err,T_S_sol,T_S_sol_err,T_L_liq,T_L_liq_err,"
    "T_L_sol,T_L_sol_err,T_sol_minus_liq,T_sol_minus_liq_err\n";

struct CoexistScanFlags {
  CoexistFlags point;
  std::string alphas = "0.94";
  std::string Tbs = "34.175";
  std::string out = "coexistence.csv";
  std::string work;
};

int run_coexist_scan(CoexistScanFlags f) {
  std::vector<double> alphas, Tbs;
  for (auto* list : {&alphas, &Tbs}) {
    const std::string& text = list == &alphas ? f.alphas : f.Tbs;
    std::string item;
    std::istringstream in(text);
    while (std::getline(in, item, ',')) list->push_back(parse_list(list == &alphas ? "alphas" : "Tbs", item, 1)[0]);
  }
  if (std::find(alphas.begin(), alphas.end(), 1.0) == alphas.end()) alphas.push_back(1.0);  // the equilibrium reference
  std::vector<ScanPoint> points;
  for (double T : Tbs)
    for (double a : alphas) points.push_back({points.size(), a, T});
  int rank = 0, ranks = 1;
#ifdef GRANMIX_HAVE_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) MPI_Comm_rank(MPI_COMM_WORLD, &rank), MPI_Comm_size(MPI_COMM_WORLD, &ranks);
#endif
  const std::filesystem::path work = f.work.empty() ? std::filesystem::path(f.out + ".points") : std::filesystem::path(f.work);
  std::filesystem::create_directories(work);
  std::vector<std::string> rows(points.size());
  int failures = 0;
  for (const ScanPoint& p : points) {
    if (static_cast<int>(p.index % ranks) != rank) continue;
    CoexistFlags pf = f.point;
    pf.run.model.alpha = p.alpha;
    pf.run.model.alpha_ss.reset(), pf.run.model.alpha_ls.reset(), pf.run.model.alpha_ll.reset();
    pf.run.model.Tb = p.Tb;
    pf.run.seed = f.point.run.seed + 1000 * p.index;  // per point, independent of ranks
    const std::filesystem::path file = work / fmt::format("point-{:04d}.json", p.index);
    const nlohmann::json key = {{"run", pf.run.to_json()}, {"phi", pf.phi}, {"replicas", pf.replicas}};
    nlohmann::json result;
    std::ifstream in(file);
    if (in) {
      nlohmann::json saved;
      try {
        in >> saved;
      } catch (...) {
      }
      if (saved.value("key", nlohmann::json()) == key) result = saved["result"];  // finished earlier: resume
    }
    if (result.is_null()) {
      int failed = 0;
      try {
        result = coexist_point(pf, &failed);
      } catch (const std::exception& e) {
        result = {{"outcome", "failed"}, {"error", e.what()}};
      }
      write_output(file.string(), nlohmann::json{{"key", key}, {"result", result}}.dump() + "\n");
    }
    if (result.value("outcome", std::string()) == "failed") ++failures;
    rows[p.index] = row_of(p, result);
    std::cerr << fmt::format("coexist-scan: alpha = {} T_b = {}: {}\n", p.alpha, p.Tb, result.value("outcome", std::string("?")));
  }
#ifdef GRANMIX_HAVE_MPI
  if (ranks > 1) {
    std::string mine;
    for (const ScanPoint& p : points)
      if (static_cast<int>(p.index % ranks) == rank) mine += fmt::format("{}\t{}", p.index, rows[p.index]);
    const std::string all = gather_text_on_root(mine);
    if (rank != 0) return failures ? kExitNoSolution : kExitOk;
    std::istringstream lines(all);
    std::string line;
    while (std::getline(lines, line)) {
      const auto tab = line.find('\t');
      rows[std::stoul(line.substr(0, tab))] = line.substr(tab + 1) + "\n";
    }
  }
#endif
  std::string table = kScanHeader;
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
    scan->callback([g, set_exit] { set_exit(run_guarded("coexist-scan", [&] { return run_coexist_scan(*g); })); });
  }
  auto f = std::make_shared<CoexistFlags>();
  f->run.aspect = 3.0;  // Lx = lambda Ly
  f->run.N = 2000;
  CLI::App* sub = app.add_subcommand("coexist", "direct fluid-S1 coexistence: slab start, aligned profiles, densities, temperatures");
  add_coexist_flags(sub, f.get());
  sub->add_option("--output,-o", f->output, "write the JSON here (atomically) instead of stdout");
  sub->callback([f, set_exit] { set_exit(run_guarded("coexist", [&] { return run_coexist(*f); })); });
}

}  // namespace granmix::cli
