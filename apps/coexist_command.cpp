// `granmix coexist`: direct coexistence of the fluid and the S1 crystal (seed
// section "Direct phase coexistence"; docs/coexistence.md). An S1 slab filling the
// box in y with free space beside it in x, run to a steady state; profiles averaged
// with the slab centred; coexistence densities and the two phases' temperatures
// from the q4 criteria and from a tanh fit, over independent replicas.
#include <fmt/format.h>

#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/fitting/profile_fit.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/theory/errors.hpp"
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
  double m = 0;
  for (double x : v) m += x;
  m /= v.size();
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  const double err = v.size() > 1 ? std::sqrt(ss / (v.size() * (v.size() - 1.0))) : 0.0;
  return {{"mean", m}, {"error", err}, {"replicas", v.size()}};
}

int run_coexist(CoexistFlags f) {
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
    if (phis.empty()) throw std::domain_error("calibration: no crystal left in any replica (the slab melted)");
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
    out["hotter"] = std::abs(m) <= 2 * e ? "equal within errors" : (m > 0 ? "crystal" : "liquid");
  }
  out["lattice"] = {{"a_x", a_x}, {"a_y", a_y}};
  if (f.calibrate) out["calibration"] = calibration;
  out["replicas"] = replicas;
  nlohmann::json parameters = f.run.to_json();
  parameters.update({{"phi", f.phi}, {"crystal_phi", f.crystal_phi}, {"replicas", f.replicas}, {"q4_solid", f.q4_solid},
                     {"q4_liquid", f.q4_liquid}, {"calibrate", f.calibrate}, {"seed_rule", "replica k uses seed + k"}});
  out["provenance"] = provenance("coexist", parameters);
  write_output(f.output, out.dump(2) + "\n");
  if (failed) std::cerr << "granmix coexist: " << failed << " replica(s) failed (see \"replicas\")\n";
  return failed == f.replicas ? kExitNoSolution : kExitOk;
}

}  // namespace

void register_coexist(CLI::App& app, std::function<void(int)> set_exit) {
  auto f = std::make_shared<CoexistFlags>();
  f->run.aspect = 3.0;  // Lx = lambda Ly
  f->run.N = 2000;
  CLI::App* sub = app.add_subcommand("coexist", "direct fluid-S1 coexistence: slab start, aligned profiles, densities, temperatures");
  sub->add_option("--config", "TOML file whose keys are these flags without dashes; flags win");
  f->run.add_to(*sub);
  sub->add_option("--phi", f->phi, "global area fraction (sets the free space beside the slab)")->capture_default_str();
  sub->add_option("--crystal-phi", f->crystal_phi, "density of the initial S1 slab if --a-x/--a-y are not given")->capture_default_str();
  sub->add_option("--replicas", f->replicas, "independent runs (seeds seed, seed+1, ...)")->capture_default_str();
  sub->add_option("--q4-solid", f->q4_solid, "bins with q4 above this are crystal")->capture_default_str();
  sub->add_option("--q4-liquid", f->q4_liquid, "bins with q4 below this are liquid")->capture_default_str();
  sub->add_flag("--calibrate", f->calibrate, "iterate the lattice spacing until the crystal is strain-free (a_x = a_y)");
  sub->add_option("--calibrate-iterations", f->calibrate_iterations, "at most this many calibration runs")->capture_default_str();
  sub->add_option("--strain-tolerance", f->strain_tolerance, "|a_x/a_y - 1| accepted as strain-free")->capture_default_str();
  sub->add_option("--jobs", f->jobs, "replicas run in parallel on this many threads (default: cores)");
  sub->add_option("--output,-o", f->output, "write the JSON here (atomically) instead of stdout");
  sub->callback([f, set_exit] { set_exit(run_guarded("coexist", [&] { return run_coexist(*f); })); });
}

}  // namespace granmix::cli
