#include "granmix/workflows/records.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "granmix/core/version.hpp"
#include "granmix/workflows/analyze.hpp"
#include "granmix/fitting/temperature.hpp"
#include "granmix/fitting/profile_fit.hpp"
#include "granmix/fitting/chi_fit.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/prediction.hpp"

#include "granmix/core/termination.hpp"
#include "granmix/workflows/diagnostics.hpp"

namespace granmix::workflows {

namespace {
// A one-component run (x_S = 0 or 1, core::species_counts) has nothing to say about the absent
// species: its T, chi, moments and pair rates are dropped rather than reported as 0 (q4, q6 and
// F_S1, large-disk order parameters, go with the large disks), and `absent_species` names it.
void drop_absent_species(nlohmann::json& j, std::uint64_t N_S, std::uint64_t N_L) {
  if (N_S > 0 && N_L > 0) return;
  const char species = N_S == 0 ? 'S' : 'L';
  const std::string X(1, species);
  auto about_absent = [&](const std::string& key) {
    if (key.rfind("T_" + X, 0) == 0 || key == "T_ratio" || key == "T_ratio_err" || key.rfind("kurtosis_" + X, 0) == 0 || key.rfind("a2_" + X, 0) == 0) return true;
    if (key.rfind("chi_", 0) == 0 && key.size() >= 6 && (key[4] == species || key[5] == species)) return true;
    return species == 'L' && (key.rfind("q4", 0) == 0 || key.rfind("q6", 0) == 0 || key.rfind("F_S1", 0) == 0);
  };
  for (auto it = j.begin(); it != j.end();) it = about_absent(it.key()) ? j.erase(it) : std::next(it);
  for (const char* rates : {"collision_frequency", "energy_loss_per_collision"})
    if (j.contains(rates))
      for (const char* pair : {"SS", "SL", "LS", "LL"})
        if (std::string(pair).find(species) != std::string::npos) j[rates].erase(pair);
  if (j.contains("timeseries")) j["timeseries"].erase("T_" + X);
  j["absent_species"] = X;
}
}  // namespace

nlohmann::json per_ordered_pair(const std::array<Estimate, 4>& values) {
  const char* names[4] = {"SS", "SL", "LS", "LL"};
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < 4; ++k) j[names[k]] = {{"mean", values[k].mean}, {"error", values[k].error}};
  return j;
}

nlohmann::json sample_summary(const sim::SampleResult& r, const sim::ModelParameters& model) {
  nlohmann::json j;
  // Format 2: chi_ij is the collision route (what the theory consumes), chi_ij_contact the
  // contact route (docs/sampler.md §5). Format 1 used chi_ij for the contact route.
  j["format"] = "granmix-sample-summary";
  j["format_version"] = kSummaryFormatVersion;
  auto put = [&j](const std::string& key, const sim::Estimate& e) {
    j[key] = e.mean;
    j[key + "_err"] = e.error;
  };
  // T_i: exact time averages; T_*_snapshot: the same temperatures from the snapshots alone.
  const std::pair<const char*, const sim::Estimate*> averages[] = {
      {"T_S", &r.T_S}, {"T_L", &r.T_L}, {"T", &r.T}, {"T_S_snapshot", &r.T_snapshot[0]},
      {"T_L_snapshot", &r.T_snapshot[1]}, {"T_snapshot", &r.T_snapshot[2]}, {"Z", &r.Z}, {"q4", &r.q4},
      {"q6", &r.q6}, {"psi6", &r.psi6}, {"F_S1", &r.F_S1}, {"kurtosis_S", &r.kurtosis[0]},
      {"kurtosis_L", &r.kurtosis[1]}, {"a2_S", &r.a2[0]}, {"a2_L", &r.a2[1]}};
  for (const auto& [key, e] : averages) put(key, *e);
  const char* pairs[3] = {"SS", "LS", "LL"};
  for (int p = 0; p < 3; ++p) {
    put(std::string("chi_") + pairs[p], r.chi[p]);
    put(std::string("chi_") + pairs[p] + "_contact", r.chi_contact[p]);
    put(std::string("chi_") + pairs[p] + "_route_difference", r.chi_difference[p]);
  }
  // Same shape as `granmix dsmc`: per ordered pair, {mean, error}.
  j["collision_frequency"] = per_ordered_pair(r.collision_frequency);
  j["energy_loss_per_collision"] = per_ordered_pair(r.energy_loss_per_collision);
  // Time-series statistics of the production snapshots (core/statistics.hpp; docs/sampler.md §6):
  // where the series becomes stationary, its correlation time and effective sample size.
  const char* names[3] = {"T_S", "T_L", "T"};
  for (int k = 0; k < 3; ++k) {
    const auto& e = r.temperature_series[k];
    j["timeseries"][names[k]] = {
        {"equilibration_time", static_cast<double>(e.equilibration_index) * r.snapshot_interval},
        {"correlation_time", 0.5 * (e.statistical_inefficiency - 1.0) * r.snapshot_interval},
        {"statistical_inefficiency", e.statistical_inefficiency},
        {"effective_samples", e.effective_samples},
        {"mean", e.mean.mean},
        {"error", e.mean.error}};
  }
  if (r.target.active) {
    // The stopping rule's verdict (docs/sampler.md §6a), per targeted key.
    nlohmann::json t = {{"reached", r.target.reached},
                        // one vocabulary with every Summary (core/termination.hpp): the limit, not a failure
                        {"termination", to_string(r.target.reached ? Termination::converged : Termination::no_convergence)},
                        {"equilibration_time", r.target.equilibration_time},
                        {"blocks_used", r.target.blocks_used},
                        {"production_time", r.production_end - r.production_start}};
    for (int k = 0; k < 5; ++k)
      t["keys"][sim::kTargetNames[k]] = {{"target", r.target.target[k]},
                                         {"relative_error", r.target.relative_error[k]},
                                         {"correlation_time", r.target.correlation_time[k]},
                                         {"effective_samples", r.target.effective_samples[k]}};
    j["target"] = t;
  }
  j.update({{"phi", r.phi}, {"N", r.N}, {"N_S", r.N_S}, {"N_L", r.N_L}, {"Lx", r.Lx}, {"Ly", r.Ly},
            {"collisions", r.collisions}, {"guarded_elastic_collisions", r.guarded_elastic},
            {"collisions_per_second", r.collisions_per_second}, {"production_wall_seconds", r.wall_seconds},
            {"blocks", r.blocks}, {"samples_per_block", r.samples_per_block},
            // the interval the snapshots came at: --sample-interval rounded to divide the blocks
            {"snapshot_interval", r.snapshot_interval}});
  drop_absent_species(j, r.N_S, r.N_L);
  // Free cooling, a production still relaxing, a missed target.
  j["stationary"] = stationary(model);
  for (const auto& d : run_diagnostics(r, model)) j[d.key] = d.message;
  return j;
}

nlohmann::json dsmc_summary(const sim::DsmcResult& r) {
  nlohmann::json j = {{"T_S", r.T_S.mean},   {"T_S_err", r.T_S.error},   {"T_L", r.T_L.mean},
                      {"T_L_err", r.T_L.error}, {"T", r.T.mean},           {"T_err", r.T.error},
                      {"T_ratio", r.T_ratio.mean}, {"T_ratio_err", r.T_ratio.error},
                      {"a2_S", r.a2_S.mean}, {"a2_S_err", r.a2_S.error}, {"a2_L", r.a2_L.mean},
                      {"a2_L_err", r.a2_L.error}};
  j["collision_frequency"] = per_ordered_pair(r.collision_frequency);
  j["energy_loss_per_collision"] = per_ordered_pair(r.energy_loss_per_collision);
  j.update({{"N_S", r.N_S}, {"N_L", r.N_L}, {"time_step", r.time_step}, {"steps", r.steps},
            {"production_time", r.production_time},
            {"collisions", r.collisions}, {"collisions_per_second", r.collisions_per_second},
            {"block_time", r.block_time}, {"snapshot_interval", r.snapshot_interval}});
  const char* names[3] = {"T_S", "T_L", "T"};
  for (int k = 0; k < 3; ++k)
    if (r.effective_samples[k] > 0)
      j["timeseries"][names[k]] = {{"correlation_time", r.correlation_time[k]}, {"effective_samples", r.effective_samples[k]}};
  for (const auto& d : dsmc_diagnostics(r)) j[d.key] = d.message;
  drop_absent_species(j, r.N_S, r.N_L);
  return j;
}

nlohmann::json model_record(const Mixture& m, const Restitution& r, const Driving& d) {
  return {{"q", m.size_ratio},
          {"xs", m.small_fraction},
          {"alpha_SS", r.SS},
          {"alpha_LS", r.LS},
          {"alpha_LL", r.LL},
          {"Tb", d.bath_temperature},
          {"gamma", d.gamma},
          {"driving", d.delta > 0.0 ? std::string("delta") : to_string(d.model)},
          {"delta", d.delta},
          {"mass_ratio", m.mass(kSmall) / m.mass(kLarge)},
          {"sigma_LS", m.contact_distance(kSmall, kLarge)},
          {"contact_rule", to_string(m.contact_rule)}};
}

nlohmann::json dsmc_parameters(const sim::DsmcOptions& o) {
  Driving d{o.driving == sim::DsmcDriving::white_noise ? DrivingModel::white_noise : DrivingModel::langevin, o.gamma,
            o.bath_temperature, o.delta};
  nlohmann::json j = model_record(o.mixture, o.restitution, d);
  if (o.delta == 0.0) j["driving"] = sim::to_string(o.driving);  // also "cooling" (no bath)
  j.update({{"phi", o.area_fraction},
            {"chi_SS", o.chi[0]},
            {"chi_LS", o.chi[1]},
            {"chi_LL", o.chi[2]},
            {"N", o.particles},
            {"dt_factor", o.time_step_factor},
            {"equilibrate", o.equilibrate},
            {"time", o.time},
            {"blocks", o.blocks},
            {"sample_every", o.sample_every},
            {"seed", o.seed}});
  return j;
}

nlohmann::json sample_parameters(const sim::ModelParameters& m, const StartSpec& start,
                                 const sim::SampleOptions& o, std::uint64_t seed) {
  Mixture mix = m.mixture();
  mix.small_fraction = start.small_fraction;
  nlohmann::json j = model_record(mix, m.restitution(), m.driving());
  j.update({{"N", start.N},
            {"aspect", start.aspect},
            {"dt", m.bath_interval},
            {"kick_schedule", sim::to_string(m.kick_schedule)},
            {"time", o.time},
            {"equilibrate", o.equilibrate},
            {"sample_interval", std::min(o.sample_interval, o.time)},
            // the snapshots' actual interval: a whole number of them per block (docs/sampler.md §6)
            {"snapshot_interval", o.snapshot_interval()},
            {"blocks", o.blocks},
            {"seed", seed},
            {"rc", o.order_cutoff},
            {"profile_bin", o.profile_bin},
            {"elastic_threshold", m.elastic_threshold},
            {"a_x", start.a_x},
            {"a_y", start.a_y},
            {"init", start.kind},
            {"initial_temperature", start.temperature},
            {"neighbour_rule", "large particles only, r < rc"}});
  if (o.targeted()) {
    for (int k = 0; k < 5; ++k) j["target_error"][sim::kTargetNames[k]] = o.target_error[k];
    j["max_time"] = o.max_time;
  }
  return j;
}

nlohmann::json provenance_record(const std::string& command, const nlohmann::json& parameters) {
  return {{"program", "granmix"}, {"version", granmix::version()}, {"git_revision", granmix::git_revision()},
          {"command", command}, {"parameters", parameters}};
}

// One point's JSON: T_S, T_L (Sonine's with --sonine, the Maxwellian values beside them),
// chi_ij, the solve, and the numbers at the predicted temperatures (docs Eqs. 9, 38, 39).
nlohmann::json prediction_record(const theory::PredictedPoint& p) {
  const char* pairs[2][2] = {{"SS", "SL"}, {"LS", "LL"}};
  nlohmann::json freq, loss;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      freq[pairs[i][j]] = p.collision_frequency[i][j];
      loss[pairs[i][j]] = p.energy_loss_per_collision[i][j];
    }
  const auto& s = p.maxwellian;
  nlohmann::json j = {{"phi", p.phi},
                      {"T_S", p.T_S()},
                      {"T_L", p.T_L()},
                      {"T", p.T()},
                      {"T_ratio", p.T_S() / p.T_L()},
                      {"chi_SS", p.chi.SS},
                      {"chi_LS", p.chi.LS},
                      {"chi_LL", p.chi.LL},
                      {"converged", p.converged()},
                      {"termination", to_string(p.termination())},
                      {"Z", p.compressibility_factor},
                      {"collision_frequency", freq},
                      {"energy_loss_per_collision", loss},
                      {"cooling_rate", {{"S", p.cooling_rate[0]}, {"L", p.cooling_rate[1]}}}};
  if (!p.chi_warning.empty()) j["chi_warning"] = p.chi_warning;
  if (p.sonine) {
    const auto& z = *p.sonine;
    j.update({{"a2_S", z.cumulants[0]},
              {"a2_L", z.cumulants[1]},
              {"maxwellian", {{"T_S", s.T_S()}, {"T_L", s.T_L()}, {"T", s.mean_temperature}}},
              {"theory", "sonine"},
              {"solver", "sonine-newton"},
              {"iterations", z.iterations},
              {"residual", z.residual_norm}});
  } else {
    j.update({{"solver", theory::to_string(s.solver)}, {"iterations", s.iterations}, {"residual", s.residual_norm}});
  }
  return j;
}

nlohmann::json phase_record(const theory::PhaseTemperatures& p) {
  nlohmann::json j = {{"phi", p.phi},       {"T_S", p.T_S},       {"T_L", p.T_L},       {"T", p.T},
                      {"chi_SS", p.chi.SS}, {"chi_LS", p.chi.LS}, {"chi_LL", p.chi.LL}, {"chi_model", p.chi_model}};
  if (!p.chi_warning.empty()) j["chi_warning"] = p.chi_warning;
  return j;
}

namespace {
const char* kPairs[3] = {"SS", "LS", "LL"};
}  // namespace

nlohmann::json chi_branch_model_record(const fitting::ChiBranchModel& m) {
  nlohmann::json pairs = nlohmann::json::object();
  for (int k = 0; k < 3; ++k) {
    const auto& f = m.pairs[k];
    pairs[std::string("chi_") + kPairs[k]] = {
        {"fitted", f.fitted},
        {"form", !f.fitted ? "chi = 0"
                 : m.branch == fitting::Branch::fluid ? "(1 + p0 phi + p1 phi^2) / (1 - phi/divergence)^2"
                                                      : "p0 / (1 - sqrt(phi/divergence)) + p1"},
        {"parameters", f.parameters}, {"errors", {f.error(0), f.error(1)}}, {"covariance", f.covariance},
        {"chi2", f.chi2}, {"points", f.points}, {"reduced_chi2", f.reduced_chi2()}, {"p_value", f.p_value},
        {"error_scale", f.error_scale}, {"rejected", f.rejected}};
  }
  return {{"branch", to_string(m.branch)}, {"divergence", m.divergence}, {"pairs", pairs}};
}

nlohmann::json curve_record(const std::vector<fitting::CurvePoint>& c) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : c)
    a.push_back({{"phi", p.phi}, {"T_S", p.T_S}, {"T_L", p.T_L}, {"T", p.T}, {"T_S_err", p.T_S_err},
                 {"T_L_err", p.T_L_err}, {"T_err", p.T_err}});
  return a;
}

nlohmann::json profile_fit_record(const fitting::ProfileFit& p) {
  return {{"phi_liq", p.phi_liq}, {"phi_liq_err", p.phi_liq_err}, {"phi_sol", p.phi_sol},
          {"phi_sol_err", p.phi_sol_err}, {"x1", p.x1}, {"x2", p.x2}, {"width", p.width},
          {"width_err", p.width_err}, {"reduced_chi2", p.reduced_chi2}, {"weighted", p.weighted},
          {"converged", p.converged()}, {"termination", to_string(p.termination)}, {"width_undetermined", p.width_undetermined},
          {"rejected", p.rejected}, {"warning", p.warning},
          {"model", "phi_liq + (phi_sol - phi_liq)/2 [tanh((x - x1)/w) - tanh((x - x2)/w)]"}};
}

nlohmann::json temperature_fit_record(const fitting::TemperatureFitSummary& s) {
  nlohmann::json fitted = nlohmann::json::object();
  for (const auto& p : s.parameters) fitted[p.name] = {{"value", p.value}, {"error", p.error}};
  return {{"parameters", fitted}, {"chi2", s.chi2}, {"dof", s.dof}, {"reduced_chi2", s.reduced_chi2},
          {"p_value", s.p_value}, {"error_scale", s.error_scale}, {"rejected", s.rejected},
          {"converged", s.converged()}, {"termination", to_string(s.termination)},
          {"ill_conditioned", s.ill_conditioned}, {"warning", s.warning}};
}

nlohmann::json point_comparison_record(const fitting::PointComparison& c) {
  return {{"branch", c.measured.branch}, {"phi", c.measured.phi}, {"T", c.measured.T},
          {"T_err", c.measured.T_err}, {"T_S", c.measured.T_S}, {"T_L", c.measured.T_L},
          {"T_theory", c.T_theory}, {"T_S_theory", c.T_S_theory}, {"T_L_theory", c.T_L_theory},
          {"relative_error", c.relative_error},
          // the measured T's error on the same scale: (T_err / T_theory)
          {"relative_error_err", c.measured.T_err / c.T_theory}, {"chi_SS", c.measured.chi.SS},
          {"chi_LS", c.measured.chi.LS}, {"chi_LL", c.measured.chi.LL}};
}

nlohmann::json analysis_record(const TrajectoryAnalysis& a) {
  auto est = [](const Estimate& e) { return nlohmann::json{{"mean", e.mean}, {"error", e.error}}; };
  nlohmann::json r = {{"frames", a.frames}, {"N", a.N}, {"N_S", a.N_S},
                      {"N_L", a.N_L}, {"phi", a.phi}, {"T_S", est(a.T_S)}, {"T_L", est(a.T_L)}, {"T", est(a.T)},
                      {"chi_SS_contact", est(a.chi_contact[0])}, {"chi_LS_contact", est(a.chi_contact[1])},
                      {"chi_LL_contact", est(a.chi_contact[2])}, {"q4", est(a.q4)}, {"q6", est(a.q6)},
                      {"psi6", est(a.psi6)}, {"F_S1", est(a.F_S1)}, {"kurtosis_S", est(a.kurtosis[0])},
                      {"kurtosis_L", est(a.kurtosis[1])}, {"overlapping_pairs_per_frame", a.overlapping_pairs}};
  if (std::isfinite(a.Z.mean)) r["Z"] = est(a.Z);
  else r["Z_note"] = "not measured: the frames carry no pressure (GSD log/md/compute/ThermodynamicQuantities/pressure, extended-XYZ pressure= or stress=)";
  if (has_collision_route(a)) {
    r["chi_SS"] = est(a.chi[0]), r["chi_LS"] = est(a.chi[1]), r["chi_LL"] = est(a.chi[2]);
    r["approach_horizon"] = a.approach_horizon;
  } else {
    r["collision_route"] = "not measured: the frames carry no velocities";
  }
  return r;
}

nlohmann::json temperature_table_record(const TemperatureTableFit& f) {
  nlohmann::json j;
  if (f.fit) j["fit"] = temperature_fit_record(*f.fit);
  nlohmann::json pts = nlohmann::json::array();
  for (std::size_t k = 0; k < f.points.size(); ++k) {
    nlohmann::json p = point_comparison_record(f.points[k]);
    if (k < f.chi_warnings.size() && !f.chi_warnings[k].empty()) p["chi_warning"] = f.chi_warnings[k];
    if (k < f.chi_errors.size() && f.chi_errors[k])
      for (int q = 0; q < 3; ++q) p[std::string("chi_") + kPairs[q] + "_err"] = (*f.chi_errors[k])[q];
    pts.push_back(std::move(p));
  }
  j["points"] = pts;
  if (f.has_curves) {
    nlohmann::json jc = nlohmann::json::object();
    for (const auto& c : f.curves)
      jc[c.branch] = {{"chi_model", chi_branch_model_record(c.fit.model)}, {"rejected", c.fit.rejected},
                      {"warning", c.fit.warning}, {"curve", curve_record(c.curve)}};
    j["curves"] = jc;
  }
  if (f.coexistence_profile_fit) {
    const auto& p = *f.coexistence_profile_fit;
    j["coexistence_profile_fit"] = {{"phi_liq", p.phi_liq}, {"phi_liq_err", p.phi_liq_err}, {"phi_sol", p.phi_sol},
                                    {"phi_sol_err", p.phi_sol_err}, {"width", p.width}, {"reduced_chi2", p.reduced_chi2}};
  }
  if (f.coexistence) {
    auto phase = [](const PhaseEstimate& e) {
      nlohmann::json p{{"phi", e.phi}, {"T", e.T}, {"T_err", e.T_err}, {"T_S", e.T_S}, {"T_L", e.T_L},
                       {"chi_source", e.chi_source}};
      if (!e.chi_warning.empty()) p["chi_warning"] = e.chi_warning;
      return p;
    };
    const auto& c = *f.coexistence;
    j["coexistence"] = {{"phi_liq", c.liquid.phi}, {"phi_sol", c.crystal.phi}, {"liquid", phase(c.liquid)},
                        {"crystal", phase(c.crystal)}, {"difference", c.difference},
                        {"difference_err", c.difference_err}, {"hotter", c.hotter}};
  }
  return j;
}

namespace {
void find_non_finite(const nlohmann::json& j, const std::string& where, std::string* found) {
  if (!found->empty()) return;
  if (j.is_number_float() && !std::isfinite(j.get<double>())) *found = where.empty() ? "/" : where;
  else if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) find_non_finite(it.value(), where + "/" + it.key(), found);
  else if (j.is_array())
    for (size_t k = 0; k < j.size(); ++k) find_non_finite(j[k], where + "/" + std::to_string(k), found);
}
}  // namespace

std::string checked_json(const nlohmann::json& j, int indent) {
  std::string where;
  find_non_finite(j, "", &where);
  if (!where.empty())
    throw std::runtime_error("internal error: the result holds a non-finite number at " + where +
                             "; nothing was written (please report this with the command line)");
  return j.dump(indent);
}

}  // namespace granmix::workflows
