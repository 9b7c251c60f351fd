// `granmix fit chi | temperature | profile` (docs/fitting.md): branch fits of
// chi_ij(phi), theory vs measured temperatures (optionally fitting alpha, gamma
// or T_b) with T(phi) curves and bands, and tanh fits of coexistence profiles.
#include <fmt/format.h>

#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/fitting/chi_fit.hpp"
#include "granmix/fitting/profile_fit.hpp"
#include "granmix/fitting/scan_table.hpp"
#include "granmix/fitting/temperature.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/workflows/table_fits.hpp"

namespace granmix::cli {
namespace {

struct FitFlags {
  ModelFlags model;
  std::string table;
  std::string branch;
  double divergence = 0.0;
  std::string free;
  std::string chi_model;    // fit temperature: chi from this theory model, not the table
  std::string coexistence;  // "phi_liq,phi_sol"
  std::string coexistence_profile;  // or: a phi(x) profile to fit with tanh interfaces
  int curve_points = 50;
  std::vector<std::string> map;  // NAME=COLUMN
  std::string profile;
  double box_length = 0.0;
  std::string output;
  std::string format = "json";
  bool override_table_model = false;
  bool strict = false;  // a quality warning (data reject the model, ill-conditioned, no convergence) exits 3
};

// With --strict a fit's quality warning is an error: the output is still written (to see why),
// and the command exits 3 (docs/fitting.md §2).
int exit_for(const FitFlags& f, bool warned, const std::string& command) {
  if (!(f.strict && warned)) return kExitOk;
  std::cerr << "granmix " << command << ": --strict: the warning above makes this exit 3\n";
  return kExitNoSolution;
}

using Columns = workflows::ColumnMap;

const char* kPairs[3] = {"SS", "LS", "LL"};

// The note for S1 rows whose crystal melted (workflows::branch_rows left them out).
void note_melted(const std::vector<double>& melted, const std::string& command) {
  if (!melted.empty())
    std::cerr << "granmix " << command << ": note: " << theory::melted_s1_note(melted) << ": left out of the S1 fit\n";
}

int run_fit_chi(FitFlags f) {
  if (f.table.empty()) throw ParameterError("table", "missing", "(a CSV with phi, chi_SS, chi_SS_err, ...)");
  adopt_chi_table_model(f.model, f.table, f.override_table_model);
  if (f.branch.empty()) throw ParameterError("branch", "missing", "{fluid, s1}");
  const Columns col(f.map);
  const theory::Mixture mixture = f.model.mixture();
  const auto t = fitting::ScanTable::read(f.table);
  t.require_columns({col("phi"), col("chi_SS"), col("chi_SS_err"), col("chi_LS"), col("chi_LS_err"), col("chi_LL"), col("chi_LL_err")});
  const fitting::Branch branch = fitting::parse_branch(f.branch);
  const workflows::BranchRows rows = workflows::branch_rows(t, f.branch, col);
  note_melted(rows.melted_phi, "fit chi");
  if (rows.rows.empty()) throw InputError(t.source() + ": no rows of branch '" + f.branch + "'");
  const auto s = fitting::fit_chi_branch(workflows::chi_points(t, rows.rows, col), mixture, {branch, f.divergence});
  nlohmann::json j = workflows::chi_branch_model_record(s.model);
  j["ill_conditioned"] = s.ill_conditioned;
  j["converged"] = s.converged();
  j["termination"] = to_string(s.termination);
  j["rejected"] = s.rejected;
  j["warning"] = s.warning;
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : workflows::chi_points(t, t.rows(f.branch), col)) {
    nlohmann::json q = {{"phi", p.phi}};
    for (int k = 0; k < 3; ++k) {
      const std::string name = std::string("chi_") + kPairs[k];
      q[name] = p.chi[k];
      q[name + "_err"] = p.error[k];
      q[name + "_fit"] = s.model.chi(k, p.phi);
      q[name + "_fit_err"] = s.model.chi_error(k, p.phi);
    }
    pts.push_back(q);
  }
  j["points"] = pts;
  nlohmann::json parameters = f.model.to_json();
  parameters.update({{"table", f.table}, {"branch", f.branch}, {"divergence", f.divergence}, {"map", f.map}});
  j["provenance"] = provenance("fit chi", parameters);
  const bool warned = s.ill_conditioned || s.rejected;
  if (warned) std::cerr << "granmix fit chi: warning: " << s.warning << '\n';
  write_output(f.output, render_result(j, f.format, "fit chi"));
  return exit_for(f, warned, "fit chi");
}

int run_fit_temperature(FitFlags f) {
  bool warned = false;
  if (f.curve_points < 2) throw ParameterError("curve-points", std::to_string(f.curve_points), "[2, inf)");
  if (f.table.empty()) throw ParameterError("table", "missing", "(a CSV with phi, chi_ij, T_S, T_S_err, T_L, T_L_err, T, T_err)");
  {
    std::vector<std::string> free;
    std::string item;
    std::istringstream in(f.free);
    while (std::getline(in, item, ',')) free.push_back(item);
    adopt_chi_table_model(f.model, f.table, f.override_table_model, free);
  }
  const Columns col(f.map);
  const theory::Mixture mixture = f.model.mixture();
  const theory::Restitution restitution = f.model.restitution();
  const theory::Driving driving = f.model.driving_model();
  const auto t = fitting::ScanTable::read(f.table);
  const bool measured_chi = f.chi_model.empty();
  if (measured_chi)
    t.require_columns({col("phi"), col("chi_SS"), col("chi_LS"), col("chi_LL"), col("T_S"), col("T_S_err"), col("T_L"),
                       col("T_L_err"), col("T"), col("T_err")});
  else
    t.require_columns({col("phi"), col("T_S"), col("T_S_err"), col("T_L"), col("T_L_err"), col("T"), col("T_err")});
  const std::vector<fitting::MeasuredPoint> points = workflows::measured_points(t, f.branch, col, measured_chi);
  // With --chi-model: chi_ij from the theory at each row (s1 rows: s1-cell), re-evaluated at each trial alpha.
  const fitting::ChiProvider chi = measured_chi ? fitting::ChiProvider{} : workflows::theory_chi(f.chi_model, mixture);
  if (points.empty()) throw InputError(t.source() + ": no rows" + (f.branch.empty() ? "" : " of branch '" + f.branch + "'"));
  nlohmann::json j;
  std::vector<fitting::PointComparison> compared;
  theory::Restitution r_used = restitution;
  theory::Driving d_used = driving;
  if (!f.free.empty()) {
    std::vector<fitting::FreeParameter> free;
    std::string item;
    std::istringstream in(f.free);
    while (std::getline(in, item, ',')) free.push_back(fitting::parse_free_parameter(item));
    const auto s = fitting::fit_temperatures(points, mixture, restitution, driving, free, chi);
    j["fit"] = workflows::temperature_fit_record(s);
    if (s.ill_conditioned || s.rejected || !s.converged()) {
      std::cerr << "granmix fit temperature: warning: " << s.warning << '\n';
      warned = true;
    }
    compared = s.points;
    r_used = s.restitution;
    d_used = s.driving;
  } else {
    compared = fitting::compare_temperatures(points, mixture, restitution, driving, chi);
  }
  // Where the theory's chi model was not validated, say so (points' chi_warning, stderr once each).
  std::vector<std::string> caveats(compared.size());
  if (!measured_chi) {
    caveats = workflows::theory_chi_caveats(f.chi_model, mixture, points, r_used);
    std::vector<std::pair<double, std::string>> at;
    for (std::size_t k = 0; k < caveats.size() && k < points.size(); ++k) at.emplace_back(points[k].phi, caveats[k]);
    warn_chi_caveats("fit temperature", "", at);  // the model may differ per branch: "the chi model"
  }
  nlohmann::json pts = nlohmann::json::array();
  // The table's chi errors, row for row (measured_points keeps the table's order), for the plots' error bars.
  const bool chi_errors = measured_chi && t.has_column(col("chi_SS_err")) && t.has_column(col("chi_LS_err")) &&
                          t.has_column(col("chi_LL_err"));
  const auto rows = t.rows(f.branch);
  for (std::size_t k = 0; k < compared.size(); ++k) {
    const auto& c = compared[k];
    nlohmann::json p = workflows::point_comparison_record(c);
    if (k < caveats.size() && !caveats[k].empty()) p["chi_warning"] = caveats[k];
    if (chi_errors && rows.size() == compared.size())
      for (const char* pair : {"chi_SS", "chi_LS", "chi_LL"})
        p[std::string(pair) + "_err"] = t.value(rows[k], col(std::string(pair) + "_err"), /*allow_zero_error=*/true);
    pts.push_back(std::move(p));
  }
  j["points"] = pts;
  // Smooth T(phi) per branch from fitted chi_ij(phi), when the table has enough points.
  const auto curves = measured_chi ? workflows::branch_curves(t, f.branch, col, mixture, r_used, d_used, f.curve_points)
                                   : std::vector<workflows::BranchCurve>{};
  if (measured_chi && t.has_column(col("chi_SS_err")) && t.has_column(col("chi_LS_err")) && t.has_column(col("chi_LL_err"))) {
    nlohmann::json jc = nlohmann::json::object();
    for (const auto& c : curves) {
      note_melted(c.melted_phi, "fit temperature");
      if (c.fit.rejected || c.fit.ill_conditioned) {
        std::cerr << "granmix fit temperature: warning: " << c.branch << " branch chi model: " << c.fit.warning << '\n';
        warned = true;
      }
      jc[c.branch] = {{"chi_model", workflows::chi_branch_model_record(c.fit.model)}, {"rejected", c.fit.rejected}, {"warning", c.fit.warning},
                      {"curve", workflows::curve_record(c.curve)}};
    }
    j["curves"] = jc;
  }
  if (!f.coexistence.empty() && !f.coexistence_profile.empty())
    throw ParameterError("coexistence", f.coexistence, "(not together with --coexistence-profile)");
  std::vector<double> coexistence_densities;
  if (!f.coexistence.empty()) coexistence_densities = parse_list("coexistence", f.coexistence, 2);
  if (!f.coexistence_profile.empty()) {
    const auto pt = fitting::ScanTable::read(f.coexistence_profile);
    pt.require_columns({"x", "phi"});
    std::vector<double> x, phi, err;
    for (const auto& r : pt.rows()) {
      x.push_back(pt.value(r, "x"));
      phi.push_back(pt.value(r, "phi"));
      if (pt.has_column("phi_err")) err.push_back(pt.value(r, "phi_err"));
    }
    const auto prof = fitting::fit_tanh_profile(x, phi, err);
    coexistence_densities = {prof.phi_liq, prof.phi_sol};
    j["coexistence_profile_fit"] = {{"phi_liq", prof.phi_liq}, {"phi_liq_err", prof.phi_liq_err},
                                    {"phi_sol", prof.phi_sol}, {"phi_sol_err", prof.phi_sol_err},
                                    {"width", prof.width}, {"reduced_chi2", prof.reduced_chi2}};
  }
  if (!coexistence_densities.empty()) {
    const std::string flag = f.coexistence.empty() ? "coexistence-profile" : "coexistence";
    const auto c = workflows::coexistence_from_curves(curves, coexistence_densities[0], coexistence_densities[1], mixture,
                                                      r_used, d_used, flag);
    auto phase_json = [](const workflows::PhaseEstimate& e, const char* name) {
      if (!e.from_fit)
        std::cerr << "granmix fit temperature: note: " << name << " at " << e.reason << ": using the theory's "
                  << e.chi_model << " chi model there, not the fitted one\n";
      if (!e.chi_warning.empty())
        std::cerr << "granmix fit temperature: warning: " << name << ": chi model '" << e.chi_model << "' at phi = "
                  << format_number(e.phi) << ": " << e.chi_warning << '\n';
      nlohmann::json j{{"phi", e.phi}, {"T", e.T}, {"T_err", e.T_err}, {"T_S", e.T_S}, {"T_L", e.T_L},
                       {"chi_source", e.chi_source}};
      if (!e.chi_warning.empty()) j["chi_warning"] = e.chi_warning;
      return j;
    };
    j["coexistence"] = {{"phi_liq", c.liquid.phi}, {"phi_sol", c.crystal.phi}, {"liquid", phase_json(c.liquid, "liquid")},
                        {"crystal", phase_json(c.crystal, "crystal")}, {"difference", c.difference},
                        {"difference_err", c.difference_err}, {"hotter", c.hotter}};
  }
  nlohmann::json parameters = f.model.to_json();
  parameters.update({{"table", f.table}, {"branch", f.branch}, {"free", f.free}, {"coexistence", f.coexistence},
                     {"chi_source", measured_chi ? "the table's chi_ij columns" : "theory model " + (f.chi_model == "" ? "default" : f.chi_model) + " (s1 rows: s1-cell)"},
                     {"coexistence_profile", f.coexistence_profile}, {"map", f.map}});
  j["provenance"] = provenance("fit temperature", parameters);
  write_output(f.output, render_result(j, f.format, "fit temperature"));
  return exit_for(f, warned, "fit temperature");
}

int run_fit_profile(const FitFlags& f) {
  if (f.profile.empty()) throw ParameterError("profile", "missing", "(a CSV with columns x, phi [, phi_err])");
  const Columns col(f.map);
  const auto t = fitting::ScanTable::read(f.profile);
  t.require_columns({col("x"), col("phi")});
  std::vector<double> x, phi, err;
  const bool has_err = t.has_column(col("phi_err"));
  for (const auto& r : t.rows()) {
    x.push_back(t.value(r, col("x")));
    phi.push_back(t.value(r, col("phi")));
    if (has_err) err.push_back(t.value(r, col("phi_err")));
  }
  const auto p = fitting::fit_tanh_profile(x, phi, err, f.box_length);
  nlohmann::json j = workflows::profile_fit_record(p);
  if (!p.warning.empty()) std::cerr << "granmix fit profile: warning: " << p.warning << '\n';
  j["provenance"] = provenance("fit profile", {{"profile", f.profile}, {"box_length", f.box_length}, {"map", f.map}});
  write_output(f.output, render_result(j, f.format, "fit profile"));
  if (!p.converged()) return kExitNoSolution;
  return exit_for(f, !p.warning.empty(), "fit profile");
}

}  // namespace

void register_fit(CLI::App& app, std::function<void(int)> set_exit) {
  CLI::App* fit = app.add_subcommand("fit", "fits: chi branch models, temperatures (alpha, gamma, T_b), tanh profiles");
  fit->require_subcommand(1);
  auto common = [](CLI::App* sub, FitFlags& f) {
    sub->add_option("--map", f.map, "NAME=COLUMN: read quantity NAME from COLUMN (your own tables)");
    sub->add_option("--output,-o", f.output, "write the result here (atomically) instead of stdout");
    add_result_format(*sub, f.format);
    sub->add_flag("--strict", f.strict,
                  "a quality warning (the data reject the model: p < 1e-3; ill-conditioned; no convergence) exits 3");
  };
  auto chi = std::make_shared<FitFlags>();
  CLI::App* c = fit->add_subcommand("chi", "fit the branch model of chi_ij(phi) to a table (weighted by the errors)");
  chi->model.add_to(*c);
  c->add_flag("--override-table-model", chi->override_table_model, "let model flags differ from the table's model line");
  c->add_option("--table", chi->table, "CSV with phi, chi_SS, chi_SS_err, chi_LS, chi_LS_err, chi_LL, chi_LL_err");
  c->add_option("--branch", chi->branch, "fluid | s1");
  c->add_option("--divergence", chi->divergence, "phi where chi diverges (default 0.84 fluid, S1 close packing)");
  common(c, *chi);
  c->callback([chi, set_exit] { set_exit(run_guarded("fit chi", [&] { return run_fit_chi(*chi); })); });

  auto temp = std::make_shared<FitFlags>();
  CLI::App* t = fit->add_subcommand("temperature", "theory vs measured T at measured chi; optionally fit alpha[,gamma|Tb]");
  temp->model.add_to(*t);
  t->add_flag("--override-table-model", temp->override_table_model, "let model flags differ from the table's model line");
  t->add_option("--table", temp->table, "CSV with phi, chi_ij, T_S, T_S_err, T_L, T_L_err, T, T_err [, branch, chi_*_err]");
  t->add_option("--branch", temp->branch, "use only this branch's rows");
  t->add_option("--free", temp->free, "parameters to fit: alpha, gamma, Tb (comma-separated)");
  t->add_option("--chi-model", temp->chi_model,
                "chi_ij from this theory model instead of the table's chi columns (a table of temperatures alone): "
                "default | lens | jenkins-mancini | henderson | s1-cell; s1 rows use s1-cell");
  t->add_option("--coexistence", temp->coexistence, "phi_liq,phi_sol: temperatures of the two phases at coexistence");
  t->add_option("--coexistence-profile", temp->coexistence_profile,
                 "CSV x,phi[,phi_err] of a direct-coexistence run: phi_liq, phi_sol from its tanh fit");
  t->add_option("--curve-points", temp->curve_points, "points of each branch's T(phi) curve")->capture_default_str()->check(decimal_integer(2, 100000));
  common(t, *temp);
  t->callback([temp, set_exit] { set_exit(run_guarded("fit temperature", [&] { return run_fit_temperature(*temp); })); });

  auto prof = std::make_shared<FitFlags>();
  CLI::App* p = fit->add_subcommand("profile", "tanh fit of a direct-coexistence profile phi(x) -> phi_liq, phi_sol");
  p->add_option("--profile", prof->profile, "CSV with columns x, phi [, phi_err] (e.g. profiles.csv of granmix sample)");
  p->add_option("--box-length", prof->box_length, "box length along x (default: bins x bin width)");
  common(p, *prof);
  p->callback([prof, set_exit] { set_exit(run_guarded("fit profile", [&] { return run_fit_profile(*prof); })); });
}

}  // namespace granmix::cli
