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

namespace granmix::cli {
namespace {

struct FitFlags {
  ModelFlags model;
  std::string table;
  std::string branch;
  double divergence = 0.0;
  std::string free;
  std::string coexistence;  // "phi_liq,phi_sol"
  std::string coexistence_profile;  // or: a phi(x) profile to fit with tanh interfaces
  int curve_points = 50;
  std::vector<std::string> map;  // NAME=COLUMN
  std::string profile;
  double box_length = 0.0;
  std::string output;
  bool override_table_model = false;
};

// Column names after --map NAME=COLUMN (for the user's own tables).
struct Columns {
  std::map<std::string, std::string> rename;
  explicit Columns(const std::vector<std::string>& maps) {
    for (const auto& m : maps) {
      const auto eq = m.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
        throw ParameterError("map", m, "NAME=COLUMN, e.g. T_S=Tsmall");
      if (m.substr(0, eq) == "branch") throw ParameterError("map", m, "(any quantity but branch: name that column 'branch')");
      rename[m.substr(0, eq)] = m.substr(eq + 1);
    }
  }
  std::string operator()(const std::string& name) const {
    const auto it = rename.find(name);
    return it == rename.end() ? name : it->second;
  }
};

const char* kPairs[3] = {"SS", "LS", "LL"};

std::vector<fitting::ChiPoint> chi_points(const fitting::ScanTable& t, const std::vector<fitting::TableRow>& rows,
                                          const Columns& col) {
  std::vector<fitting::ChiPoint> out;
  for (const auto& r : rows) {
    fitting::ChiPoint p{t.value(r, col("phi")), {}, {}};
    for (int k = 0; k < 3; ++k) {
      p.chi[k] = t.value(r, col(std::string("chi_") + kPairs[k]));
      // Contact values of disks stay far below 1e6 even a hair from jamming: larger is not chi.
      if (!(p.chi[k] >= 0 && p.chi[k] <= 1e6))
        throw InputError(t.source() + ":" + std::to_string(r.line) + ": column '" + col(std::string("chi_") + kPairs[k]) +
                         "' = " + format_number(p.chi[k]) + " is outside [0, 1e6] (a contact value)");
      // A zero chi with a zero error (S-S in S1) is allowed: such a pair is not fitted.
      p.error[k] = t.value(r, col(std::string("chi_") + kPairs[k] + "_err"), p.chi[k] == 0.0);
    }
    out.push_back(p);
  }
  return out;
}

nlohmann::json model_json(const fitting::ChiBranchModel& m) {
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

// Rows of the S1 branch whose crystal melted during the run (F_S1 < 0.5, when the table
// has the column) are fluid points mislabelled by their start: never fitted as S1.
constexpr double kMeltedFS1 = 0.5;
std::vector<fitting::TableRow> crystal_rows(const fitting::ScanTable& t, const std::vector<fitting::TableRow>& rows,
                                            const Columns& col, const std::string& command) {
  if (!t.has_column(col("F_S1"))) return rows;
  std::vector<fitting::TableRow> kept;
  std::string melted;
  for (const auto& r : rows) {
    if (t.value(r, col("F_S1")) < kMeltedFS1) melted += (melted.empty() ? "" : ", ") + format_number(t.value(r, col("phi")));
    else kept.push_back(r);
  }
  if (!melted.empty())
    std::cerr << "granmix " << command << ": note: s1 rows at phi = " << melted << " have F_S1 < " << kMeltedFS1
              << " (the crystal melted): left out of the S1 fit\n";
  return kept;
}

fitting::ChiFitSummary fit_branch(const fitting::ScanTable& t, const std::string& branch, const Columns& col,
                                  const theory::Mixture& mixture, double divergence) {
  const fitting::Branch b = fitting::parse_branch(branch);
  const auto rows = b == fitting::Branch::s1 ? crystal_rows(t, t.rows(branch), col, "fit chi") : t.rows(branch);
  if (rows.empty()) throw InputError(t.source() + ": no rows of branch '" + branch + "'");
  return fitting::fit_chi_branch(chi_points(t, rows, col), mixture, {b, divergence});
}

int run_fit_chi(FitFlags f) {
  if (f.table.empty()) throw ParameterError("table", "missing", "(a CSV with phi, chi_SS, chi_SS_err, ...)");
  adopt_chi_table_model(f.model, f.table, f.override_table_model);
  if (f.branch.empty()) throw ParameterError("branch", "missing", "{fluid, s1}");
  const Columns col(f.map);
  const theory::Mixture mixture = f.model.mixture();
  const auto t = fitting::ScanTable::read(f.table);
  t.require_columns({col("phi"), col("chi_SS"), col("chi_SS_err"), col("chi_LS"), col("chi_LS_err"), col("chi_LL"), col("chi_LL_err")});
  const auto s = fit_branch(t, f.branch, col, mixture, f.divergence);
  nlohmann::json j = model_json(s.model);
  j["ill_conditioned"] = s.ill_conditioned;
  j["rejected"] = s.rejected;
  j["warning"] = s.warning;
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : chi_points(t, t.rows(f.branch), col)) {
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
  if (s.ill_conditioned || s.rejected) std::cerr << "granmix fit chi: warning: " << s.warning << '\n';
  write_output(f.output, checked_dump(j, 2) + "\n");
  return kExitOk;
}

nlohmann::json curve_json(const std::vector<fitting::CurvePoint>& c) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : c)
    a.push_back({{"phi", p.phi}, {"T_S", p.T_S}, {"T_L", p.T_L}, {"T", p.T}, {"T_S_err", p.T_S_err},
                 {"T_L_err", p.T_L_err}, {"T_err", p.T_err}});
  return a;
}

int run_fit_temperature(FitFlags f) {
  if (f.curve_points < 2) throw ParameterError("curve-points", static_cast<double>(f.curve_points), "[2, inf)");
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
  t.require_columns({col("phi"), col("chi_SS"), col("chi_LS"), col("chi_LL"), col("T_S"), col("T_S_err"), col("T_L"),
                     col("T_L_err"), col("T"), col("T_err")});
  std::vector<fitting::MeasuredPoint> points;
  for (const auto& r : t.rows(f.branch)) {
    fitting::MeasuredPoint p;
    p.branch = r.branch.empty() ? "fluid" : r.branch;
    p.phi = t.value(r, col("phi"));
    p.chi = {t.value(r, col("chi_SS")), t.value(r, col("chi_LS")), t.value(r, col("chi_LL"))};
    for (int k = 0; k < 3; ++k)
      if ((&p.chi.SS)[k] < 0)
        throw InputError(t.source() + ":" + std::to_string(r.line) + ": column '" + col(std::string("chi_") + kPairs[k]) + "' is negative");
    p.T_S = t.value(r, col("T_S")), p.T_S_err = t.value(r, col("T_S_err"));
    p.T_L = t.value(r, col("T_L")), p.T_L_err = t.value(r, col("T_L_err"));
    p.T = t.value(r, col("T")), p.T_err = t.value(r, col("T_err"));
    points.push_back(p);
  }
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
    const auto s = fitting::fit_temperatures(points, mixture, restitution, driving, free);
    nlohmann::json fitted = nlohmann::json::object();
    for (const auto& p : s.parameters) fitted[p.name] = {{"value", p.value}, {"error", p.error}};
    j["fit"] = {{"parameters", fitted}, {"chi2", s.chi2}, {"dof", s.dof}, {"reduced_chi2", s.reduced_chi2},
                {"p_value", s.p_value}, {"error_scale", s.error_scale}, {"rejected", s.rejected},
                {"converged", s.converged}, {"ill_conditioned", s.ill_conditioned}, {"warning", s.warning}};
    if (s.ill_conditioned || s.rejected || !s.converged)
      std::cerr << "granmix fit temperature: warning: " << s.warning << '\n';
    compared = s.points;
    r_used = s.restitution;
    d_used = s.driving;
  } else {
    compared = fitting::compare_temperatures(points, mixture, restitution, driving);
  }
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& c : compared)
    pts.push_back({{"branch", c.measured.branch}, {"phi", c.measured.phi}, {"T", c.measured.T},
                   {"T_err", c.measured.T_err}, {"T_S", c.measured.T_S}, {"T_L", c.measured.T_L},
                   {"T_theory", c.T_theory}, {"T_S_theory", c.T_S_theory}, {"T_L_theory", c.T_L_theory},
                   {"relative_error", c.relative_error}, {"chi_SS", c.measured.chi.SS}, {"chi_LS", c.measured.chi.LS},
                   {"chi_LL", c.measured.chi.LL}});
  j["points"] = pts;
  // Smooth T(phi) per branch from fitted chi_ij(phi), when the table has enough points.
  std::map<std::string, fitting::ChiBranchModel> models;
  std::map<std::string, std::pair<double, double>> data_ranges;  // phi range of each fitted branch
  if (t.has_column(col("chi_SS_err")) && t.has_column(col("chi_LS_err")) && t.has_column(col("chi_LL_err"))) {
    nlohmann::json curves = nlohmann::json::object();
    for (const char* b : {"fluid", "s1"}) {
      auto rows = t.has_column(col("branch")) ? t.rows(b) : (std::string(b) == "fluid" ? t.rows() : std::vector<fitting::TableRow>{});
      if (std::string(b) == "s1") rows = crystal_rows(t, rows, col, "fit temperature");
      if (rows.size() < 3 || (!f.branch.empty() && f.branch != b)) continue;
      const auto fit = fitting::fit_chi_branch(chi_points(t, rows, col), mixture, {fitting::parse_branch(b), 0.0});
      double lo = 1, hi = 0;
      for (const auto& r : rows) lo = std::min(lo, t.value(r, col("phi"))), hi = std::max(hi, t.value(r, col("phi")));
      std::vector<double> grid;
      for (int k = 0; k < f.curve_points; ++k) grid.push_back(lo + (hi - lo) * k / std::max(1, f.curve_points - 1));
      if (fit.rejected || fit.ill_conditioned)
        std::cerr << "granmix fit temperature: warning: " << b << " branch chi model: " << fit.warning << '\n';
      curves[b] = {{"chi_model", model_json(fit.model)}, {"rejected", fit.rejected}, {"warning", fit.warning},
                   {"curve", curve_json(fitting::temperature_curve(fit.model, mixture, r_used, d_used, grid))}};
      models[b] = fit.model;
      data_ranges[b] = {lo, hi};
    }
    j["curves"] = curves;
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
    const auto& v = coexistence_densities;
    const std::string flag = f.coexistence.empty() ? "coexistence-profile" : "coexistence";
    const std::string given = fmt::format("{},{}", v[0], v[1]);
    if (!(v[0] > 0 && v[0] < v[1] && v[1] < 1))
      throw ParameterError(flag, given, "phi_liq,phi_sol with 0 < phi_liq < phi_sol < 1");
    // Each phase from its fitted branch model where the table has data there; outside
    // the data the branch's theory model (never a fitted model extrapolated past its data).
    nlohmann::json phases = nlohmann::json::object();
    double T[2] = {0, 0}, T_err[2] = {0, 0};
    const char* branch_names[2] = {"fluid", "s1"};
    const char* phase_names[2] = {"liquid", "crystal"};
    for (int k = 0; k < 2; ++k) {
      const double phi = v[k];
      const auto range = data_ranges.find(branch_names[k]);
      const bool inside = models.count(branch_names[k]) && range != data_ranges.end() &&
                          phi >= range->second.first - 1e-9 && phi <= range->second.second + 1e-9;
      nlohmann::json j_phase;
      if (inside) {
        const auto point = fitting::temperature_curve(models[branch_names[k]], mixture, r_used, d_used, {phi}).front();
        T[k] = point.T, T_err[k] = point.T_err;
        j_phase = {{"phi", phi}, {"T", point.T}, {"T_err", point.T_err}, {"T_S", point.T_S}, {"T_L", point.T_L},
                   {"chi_source", std::string("fitted ") + branch_names[k] + " branch model (inside its data)"}};
      } else {
        const auto model = theory::make_default_chi(theory::parse_phase(branch_names[k]), mixture, r_used);
        const auto p = theory::phase_temperatures(mixture, r_used, d_used, phi, *model);
        T[k] = p.T;
        std::string why = range == data_ranges.end()
                              ? std::string("no ") + branch_names[k] + " rows with chi_*_err in the table"
                              : fmt::format("phi = {} outside the {} data [{}, {}]", phi, branch_names[k],
                                            range->second.first, range->second.second);
        std::cerr << "granmix fit temperature: note: " << phase_names[k] << " at " << why << ": using the theory's "
                  << model->name() << " chi model there, not the fitted one\n";
        j_phase = {{"phi", phi}, {"T", p.T}, {"T_err", 0.0}, {"T_S", p.T_S}, {"T_L", p.T_L},
                   {"chi_source", model->name() + " (" + why + ")"}};
      }
      phases[phase_names[k]] = j_phase;
    }
    const double difference = T[1] - T[0], difference_err = std::hypot(T_err[0], T_err[1]);
    j["coexistence"] = {{"phi_liq", v[0]}, {"phi_sol", v[1]}, {"liquid", phases["liquid"]},
                        {"crystal", phases["crystal"]}, {"difference", difference},
                        {"difference_err", difference_err}, {"hotter", theory::hotter_phase(difference, difference_err)}};
  }
  nlohmann::json parameters = f.model.to_json();
  parameters.update({{"table", f.table}, {"branch", f.branch}, {"free", f.free}, {"coexistence", f.coexistence},
                     {"coexistence_profile", f.coexistence_profile}, {"map", f.map}});
  j["provenance"] = provenance("fit temperature", parameters);
  write_output(f.output, checked_dump(j, 2) + "\n");
  return kExitOk;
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
  nlohmann::json j = {{"phi_liq", p.phi_liq}, {"phi_liq_err", p.phi_liq_err}, {"phi_sol", p.phi_sol},
                      {"phi_sol_err", p.phi_sol_err}, {"x1", p.x1}, {"x2", p.x2}, {"width", p.width},
                      {"width_err", p.width_err}, {"reduced_chi2", p.reduced_chi2}, {"weighted", p.weighted},
                      {"converged", p.converged}, {"width_undetermined", p.width_undetermined},
                      {"rejected", p.rejected}, {"warning", p.warning},
                      {"model", "phi_liq + (phi_sol - phi_liq)/2 [tanh((x - x1)/w) - tanh((x - x2)/w)]"}};
  if (!p.warning.empty()) std::cerr << "granmix fit profile: warning: " << p.warning << '\n';
  j["provenance"] = provenance("fit profile", {{"profile", f.profile}, {"box_length", f.box_length}, {"map", f.map}});
  write_output(f.output, checked_dump(j, 2) + "\n");
  return p.converged ? kExitOk : kExitNoSolution;
}

}  // namespace

void register_fit(CLI::App& app, std::function<void(int)> set_exit) {
  CLI::App* fit = app.add_subcommand("fit", "fits: chi branch models, temperatures (alpha, gamma, T_b), tanh profiles");
  fit->require_subcommand(1);
  auto common = [](CLI::App* sub, FitFlags& f) {
    sub->add_option("--map", f.map, "NAME=COLUMN: read quantity NAME from COLUMN (your own tables)");
    sub->add_option("--output,-o", f.output, "write the JSON here (atomically) instead of stdout");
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
