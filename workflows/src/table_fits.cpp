#include "granmix/workflows/table_fits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "granmix/core/errors.hpp"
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

}  // namespace granmix::workflows
