#include "granmix/workflows/table_fits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "granmix/core/errors.hpp"
#include "granmix/fitting/temperature.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/contact_values.hpp"

namespace granmix::workflows {
namespace {
const char* kPairs[3] = {"SS", "LS", "LL"};
}

ColumnMap::ColumnMap(const std::vector<std::string>& maps) {
  for (const auto& m : maps) {
    const auto eq = m.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
      throw ParameterError("map", m, "NAME=COLUMN, e.g. T_S=Tsmall");
    if (m.substr(0, eq) == "branch") throw ParameterError("map", m, "(any quantity but branch: name that column 'branch')");
    rename_[m.substr(0, eq)] = m.substr(eq + 1);
  }
}

std::string ColumnMap::operator()(const std::string& name) const {
  const auto it = rename_.find(name);
  return it == rename_.end() ? name : it->second;
}

BranchRows branch_rows(const fitting::ScanTable& t, const std::string& branch, const ColumnMap& col) {
  BranchRows out;
  std::vector<fitting::TableRow> rows = t.rows(branch);
  if (branch != "s1" || !t.has_column(col("F_S1"))) {
    out.rows = std::move(rows);
    return out;
  }
  for (auto& r : rows) {
    if (t.value(r, col("F_S1")) < kMeltedFS1) out.melted_phi.push_back(t.value(r, col("phi")));
    else out.rows.push_back(std::move(r));
  }
  return out;
}

std::vector<fitting::ChiPoint> chi_points(const fitting::ScanTable& t, const std::vector<fitting::TableRow>& rows,
                                          const ColumnMap& col) {
  std::vector<fitting::ChiPoint> out;
  for (const auto& r : rows) {
    fitting::ChiPoint p{t.value(r, col("phi")), {}, {}};
    for (int k = 0; k < 3; ++k) {
      const std::string name = col(std::string("chi_") + kPairs[k]);
      p.chi[k] = t.value(r, name);
      // Contact values of disks stay far below 1e6 even a hair from jamming: larger is not chi.
      if (!(p.chi[k] >= 0 && p.chi[k] <= 1e6))
        throw InputError(t.source() + ":" + std::to_string(r.line) + ": column '" + name + "' = " +
                         format_number(p.chi[k]) + " is outside [0, 1e6] (a contact value)");
      // A zero chi with a zero error (S-S in S1) is allowed: such a pair is not fitted.
      p.error[k] = t.value(r, col(std::string("chi_") + kPairs[k] + "_err"), p.chi[k] == 0.0);
    }
    out.push_back(p);
  }
  return out;
}

std::vector<fitting::MeasuredPoint> measured_points(const fitting::ScanTable& t, const std::string& branch,
                                                    const ColumnMap& col, bool with_chi) {
  std::vector<fitting::MeasuredPoint> points;
  for (const auto& r : t.rows(branch)) {
    fitting::MeasuredPoint p;
    p.branch = r.branch.empty() ? "fluid" : r.branch;
    p.phi = t.value(r, col("phi"));
    if (with_chi) p.chi = {t.value(r, col("chi_SS")), t.value(r, col("chi_LS")), t.value(r, col("chi_LL"))};
    for (int k = 0; k < 3 && with_chi; ++k)
      if ((&p.chi.SS)[k] < 0)
        throw InputError(t.source() + ":" + std::to_string(r.line) + ": column '" + col(std::string("chi_") + kPairs[k]) +
                         "' is negative");
    p.T_S = t.value(r, col("T_S")), p.T_S_err = t.value(r, col("T_S_err"));
    p.T_L = t.value(r, col("T_L")), p.T_L_err = t.value(r, col("T_L_err"));
    p.T = t.value(r, col("T")), p.T_err = t.value(r, col("T_err"));
    points.push_back(p);
  }
  return points;
}

std::vector<BranchCurve> branch_curves(const fitting::ScanTable& t, const std::string& branch, const ColumnMap& col,
                                       const theory::Mixture& mixture, const theory::Restitution& restitution,
                                       const theory::Driving& driving, int points) {
  if (points < 2) throw ParameterError("curve-points", std::to_string(points), "[2, inf)");
  std::vector<BranchCurve> curves;
  if (!(t.has_column(col("chi_SS_err")) && t.has_column(col("chi_LS_err")) && t.has_column(col("chi_LL_err"))))
    return curves;
  for (const char* b : {"fluid", "s1"}) {
    if (!branch.empty() && branch != b) continue;
    if (!t.has_column("branch") && std::string(b) == "s1") continue;  // a table without branches is a fluid
    BranchRows rows = branch_rows(t, b, col);
    if (rows.rows.size() < 3) continue;
    BranchCurve c;
    c.branch = b;
    c.melted_phi = rows.melted_phi;
    c.fit = fitting::fit_chi_branch(chi_points(t, rows.rows, col), mixture, {fitting::parse_branch(b), 0.0});
    c.phi_min = 1, c.phi_max = 0;
    for (const auto& r : rows.rows)
      c.phi_min = std::min(c.phi_min, t.value(r, col("phi"))), c.phi_max = std::max(c.phi_max, t.value(r, col("phi")));
    std::vector<double> grid;
    for (int k = 0; k < points; ++k) grid.push_back(c.phi_min + (c.phi_max - c.phi_min) * k / (points - 1));
    c.curve = fitting::temperature_curve(c.fit.model, mixture, restitution, driving, grid);
    curves.push_back(std::move(c));
  }
  return curves;
}

TableCoexistence coexistence_from_curves(const std::vector<BranchCurve>& curves, double phi_liq, double phi_sol,
                                         const theory::Mixture& mixture, const theory::Restitution& restitution,
                                         const theory::Driving& driving, const std::string& flag) {
  if (!(phi_liq > 0 && phi_liq < phi_sol && phi_sol < 1))
    throw ParameterError(flag, fmt::format("{},{}", phi_liq, phi_sol), "phi_liq,phi_sol with 0 < phi_liq < phi_sol < 1");
  TableCoexistence out;
  const char* branches[2] = {"fluid", "s1"};
  const double phis[2] = {phi_liq, phi_sol};
  PhaseEstimate* phases[2] = {&out.liquid, &out.crystal};
  for (int k = 0; k < 2; ++k) {
    PhaseEstimate& e = *phases[k];
    e.phi = phis[k];
    const auto c = std::find_if(curves.begin(), curves.end(), [&](const BranchCurve& b) { return b.branch == branches[k]; });
    const bool inside = c != curves.end() && e.phi >= c->phi_min - 1e-9 && e.phi <= c->phi_max + 1e-9;
    if (inside) {
      const auto point = fitting::temperature_curve(c->fit.model, mixture, restitution, driving, {e.phi}).front();
      e.T = point.T, e.T_err = point.T_err, e.T_S = point.T_S, e.T_L = point.T_L;
      e.from_fit = true;
      e.chi_source = std::string("fitted ") + branches[k] + " branch model (inside its data)";
      continue;
    }
    const auto model = theory::make_default_chi(theory::parse_phase(branches[k]), mixture, restitution);
    const auto p = theory::phase_temperatures(mixture, restitution, driving, e.phi, *model);
    e.T = p.T, e.T_err = 0, e.T_S = p.T_S, e.T_L = p.T_L;
    const std::string why = c == curves.end()
                                ? std::string("no fitted ") + branches[k] +
                                      " branch (a fit needs at least 3 rows with chi_*_err; S1 rows whose crystal "
                                      "melted do not count)"
                                : fmt::format("phi = {} outside the {} data [{}, {}]", e.phi, branches[k], c->phi_min,
                                              c->phi_max);
    e.chi_source = model->name() + " (" + why + ")";
    e.chi_model = model->name();
    e.chi_warning = p.chi_warning;
    e.reason = why;
  }
  out.difference = out.crystal.T - out.liquid.T;
  out.difference_err = std::hypot(out.liquid.T_err, out.crystal.T_err);
  out.hotter = theory::hotter_phase(out.difference, out.difference_err);
  return out;
}

fitting::ChiProvider theory_chi(const std::string& model, const theory::Mixture& mixture) {
  const std::string name = model == "default" ? "" : model;
  const theory::Restitution any = theory::Restitution::uniform(1.0);
  std::shared_ptr<const theory::ContactValueModel> named;
  theory::Phase named_phase = theory::Phase::fluid;
  if (!name.empty()) {
    named = theory::make_chi_model(name, any);  // throws ParameterError("chi-model", ...)
    if (name == "s1-cell") named_phase = theory::Phase::s1;
    named->check_mixture(mixture);
  }
  // Fluid models do not depend on alpha: one instance. s1-cell does: made per restitution.
  std::shared_ptr<const theory::ContactValueModel> fluid =
      named && named_phase == theory::Phase::fluid ? named
                                                   : std::shared_ptr<const theory::ContactValueModel>(
                                                         theory::make_default_chi(theory::Phase::fluid, mixture, any));
  const bool named_s1 = named && named_phase == theory::Phase::s1;
  return [fluid, named_s1, mixture](const fitting::MeasuredPoint& p, const theory::Restitution& r) {
    if (p.branch == "s1") {
      const auto s1 = named_s1 ? theory::make_s1_cell_chi(r) : theory::make_default_chi(theory::Phase::s1, mixture, r);
      return s1->evaluate(mixture, p.phi);
    }
    return fluid->evaluate(mixture, p.phi);
  };
}

std::vector<std::string> theory_chi_caveats(const std::string& model, const theory::Mixture& mixture,
                                            const std::vector<fitting::MeasuredPoint>& points,
                                            const theory::Restitution& r) {
  const std::string name = model == "default" ? "" : model;
  std::vector<std::string> out;
  for (const auto& p : points) {
    const theory::Phase phase = p.branch == "s1" ? theory::Phase::s1 : theory::Phase::fluid;
    const bool named_applies = !name.empty() && (name == "s1-cell") == (phase == theory::Phase::s1);
    const auto m = named_applies ? theory::make_chi_model(name, r) : theory::make_default_chi(phase, mixture, r);
    out.push_back(m->caveat(mixture, p.phi));
  }
  return out;
}

std::vector<std::string> chi_caveat_warnings(const std::string& model,
                                             const std::vector<std::pair<double, std::string>>& caveats) {
  std::vector<std::pair<std::string, std::vector<double>>> groups;  // by caveat, in order of first phi
  for (const auto& [phi, text] : caveats) {
    if (text.empty()) continue;
    auto g = std::find_if(groups.begin(), groups.end(), [&](const auto& x) { return x.first == text; });
    if (g == groups.end()) groups.push_back({text, {phi}});
    else g->second.push_back(phi);
  }
  const std::string who = model.empty() ? "the chi model" : "chi model '" + model + "'";
  std::vector<std::string> out;
  for (const auto& [text, phis] : groups) {
    std::string where = fmt::format("phi = {:.6g}", phis.front());
    if (phis.size() > 1) where += fmt::format(" .. {:.6g} ({} points)", phis.back(), phis.size());
    out.push_back("warning: " + who + " at " + where + ": " + text);
  }
  return out;
}

fitting::ProfileFit fit_table_profile(const fitting::ScanTable& t, const ColumnMap& col, double box_length) {
  t.require_columns({col("x"), col("phi")});
  std::vector<double> x, phi, err;
  const bool has_err = t.has_column(col("phi_err"));
  for (const auto& r : t.rows()) {
    x.push_back(t.value(r, col("x")));
    phi.push_back(t.value(r, col("phi")));
    if (has_err) err.push_back(t.value(r, col("phi_err")));
  }
  return fitting::fit_tanh_profile(x, phi, err, box_length);
}

void TemperatureTableOptions::validate() const {
  if (curve_points < 2 || curve_points > 100000)
    throw ParameterError("curve-points", std::to_string(curve_points), "[2, 100000]");
  if (coexistence && !coexistence_profile.empty())
    throw ParameterError("coexistence", fmt::format("{},{}", (*coexistence)[0], (*coexistence)[1]),
                         "(not together with --coexistence-profile)");
  for (const auto& f : free) fitting::parse_free_parameter(f);  // names the bad one
}

TemperatureTableFit fit_temperature_table(const fitting::ScanTable& t, const theory::Mixture& mixture,
                                          const theory::Restitution& restitution, const theory::Driving& driving,
                                          const TemperatureTableOptions& o) {
  o.validate();
  const ColumnMap& col = o.columns;
  TemperatureTableFit out;
  const bool measured_chi = o.chi_model.empty();
  if (measured_chi)
    t.require_columns({col("phi"), col("chi_SS"), col("chi_LS"), col("chi_LL"), col("T_S"), col("T_S_err"), col("T_L"),
                       col("T_L_err"), col("T"), col("T_err")});
  else
    t.require_columns({col("phi"), col("T_S"), col("T_S_err"), col("T_L"), col("T_L_err"), col("T"), col("T_err")});
  const std::vector<fitting::MeasuredPoint> points = measured_points(t, o.branch, col, measured_chi);
  // With a chi model: chi_ij from the theory at each row (s1 rows: s1-cell), re-evaluated at each trial alpha.
  const fitting::ChiProvider chi = measured_chi ? fitting::ChiProvider{} : theory_chi(o.chi_model, mixture);
  if (points.empty()) throw InputError(t.source() + ": no rows" + (o.branch.empty() ? "" : " of branch '" + o.branch + "'"));
  theory::Restitution r_used = restitution;
  theory::Driving d_used = driving;
  if (!o.free.empty()) {
    std::vector<fitting::FreeParameter> free;
    for (const auto& f : o.free) free.push_back(fitting::parse_free_parameter(f));
    out.fit = fitting::fit_temperatures(points, mixture, restitution, driving, free, chi);
    if (out.fit->ill_conditioned || out.fit->rejected || !out.fit->converged()) {
      out.messages.push_back("warning: " + out.fit->warning);
      out.warned = true;
    }
    out.points = out.fit->points;
    r_used = out.fit->restitution;
    d_used = out.fit->driving;
  } else {
    out.points = fitting::compare_temperatures(points, mixture, restitution, driving, chi);
  }
  // Where the theory's chi model was not validated, say so (per point, and once per caveat).
  out.chi_warnings.assign(out.points.size(), "");
  if (!measured_chi) {
    out.chi_warnings = theory_chi_caveats(o.chi_model, mixture, points, r_used);
    std::vector<std::pair<double, std::string>> at;
    for (std::size_t k = 0; k < out.chi_warnings.size() && k < points.size(); ++k)
      at.emplace_back(points[k].phi, out.chi_warnings[k]);
    for (auto& m : chi_caveat_warnings("", at)) out.messages.push_back(std::move(m));  // may differ per branch
  }
  // The table's chi errors, row for row (measured_points keeps the table's order), for the plots' error bars.
  const bool chi_errors = measured_chi && t.has_column(col("chi_SS_err")) && t.has_column(col("chi_LS_err")) &&
                          t.has_column(col("chi_LL_err"));
  const auto rows = t.rows(o.branch);
  out.chi_errors.assign(out.points.size(), std::nullopt);
  if (chi_errors && rows.size() == out.points.size())
    for (std::size_t k = 0; k < rows.size(); ++k) {
      std::array<double, 3> e{};
      for (int p = 0; p < 3; ++p) e[p] = t.value(rows[k], col(std::string("chi_") + kPairs[p] + "_err"), /*allow_zero_error=*/true);
      out.chi_errors[k] = e;
    }
  // Smooth T(phi) per branch from fitted chi_ij(phi), when the table has enough points.
  if (measured_chi) out.curves = branch_curves(t, o.branch, col, mixture, r_used, d_used, o.curve_points);
  out.has_curves = chi_errors;
  if (out.has_curves)
    for (const auto& c : out.curves) {
      if (!c.melted_phi.empty()) out.messages.push_back("note: " + theory::melted_s1_note(c.melted_phi) + ": left out of the S1 fit");
      if (c.fit.rejected || c.fit.ill_conditioned) {
        out.messages.push_back("warning: " + c.branch + " branch chi model: " + c.fit.warning);
        out.warned = true;
      }
    }
  std::optional<std::array<double, 2>> densities = o.coexistence;
  if (!o.coexistence_profile.empty()) {
    out.coexistence_profile_fit = fit_table_profile(fitting::ScanTable::read(o.coexistence_profile));
    densities = std::array<double, 2>{out.coexistence_profile_fit->phi_liq, out.coexistence_profile_fit->phi_sol};
  }
  if (densities) {
    const std::string flag = o.coexistence ? "coexistence" : "coexistence-profile";
    out.coexistence = coexistence_from_curves(out.curves, (*densities)[0], (*densities)[1], mixture, r_used, d_used, flag);
    for (const auto* e : {&out.coexistence->liquid, &out.coexistence->crystal}) {
      const char* name = e == &out.coexistence->liquid ? "liquid" : "crystal";
      if (!e->from_fit)
        out.messages.push_back(fmt::format("note: {} at {}: using the theory's {} chi model there, not the fitted one", name,
                                           e->reason, e->chi_model));
      if (!e->chi_warning.empty())
        out.messages.push_back(fmt::format("warning: {}: chi model '{}' at phi = {}: {}", name, e->chi_model,
                                           format_number(e->phi), e->chi_warning));
    }
  }
  return out;
}

}  // namespace granmix::workflows
