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
  if (f.table.empty()) throw ParameterError("table", "missing", "(a CSV with phi, chi_ij, T_S, T_S_err, T_L, T_L_err, T, T_err)");
  workflows::TemperatureTableOptions o;
  std::string item;
  for (std::istringstream in(f.free); std::getline(in, item, ',');) o.free.push_back(item);
  o.branch = f.branch, o.chi_model = f.chi_model, o.curve_points = f.curve_points, o.columns = Columns(f.map);
  o.coexistence_profile = f.coexistence_profile;
  if (!f.coexistence.empty()) {
    const auto d = parse_list("coexistence", f.coexistence, 2);
    o.coexistence = std::array<double, 2>{d[0], d[1]};
  }
  o.validate();
  adopt_chi_table_model(f.model, f.table, f.override_table_model, o.free);
  const auto fit = workflows::fit_temperature_table(fitting::ScanTable::read(f.table), f.model.mixture(),
                                                    f.model.restitution(), f.model.driving_model(), o);
  for (const auto& m : fit.messages) std::cerr << "granmix fit temperature: " << m << '\n';
  nlohmann::json j = workflows::temperature_table_record(fit);
  nlohmann::json parameters = f.model.to_json();
  parameters.update({{"table", f.table}, {"branch", f.branch}, {"free", f.free}, {"coexistence", f.coexistence},
                     {"chi_source", f.chi_model.empty() ? "the table's chi_ij columns" : "theory model " + f.chi_model + " (s1 rows: s1-cell)"},
                     {"coexistence_profile", f.coexistence_profile}, {"map", f.map}});
  j["provenance"] = provenance("fit temperature", parameters);
  write_output(f.output, render_result(j, f.format, "fit temperature"));
  return exit_for(f, fit.warned, "fit temperature");
}

int run_fit_profile(const FitFlags& f) {
  if (f.profile.empty()) throw ParameterError("profile", "missing", "(a CSV with columns x, phi [, phi_err])");
  const Columns col(f.map);
  const auto p = workflows::fit_table_profile(fitting::ScanTable::read(f.profile), col, f.box_length);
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
