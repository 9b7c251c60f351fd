#include "granmix/fitting/temperature.hpp"
#include "granmix/fitting/chi_fit.hpp"

#include "granmix/theory/coexistence.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <sstream>

#include "granmix/core/errors.hpp"
#include "ceres_termination.hpp"
#include "error_bars.hpp"
#include "granmix/theory/steady_state.hpp"

namespace granmix::fitting {
namespace {

theory::Temperatures solve(const theory::Mixture& m, double phi, const theory::Restitution& r,
                           const theory::Driving& d, const theory::ContactValues& chi) {
  const theory::EnergyBalance balance(m, phi, r, d, chi);
  const theory::SteadyStateSummary s = theory::steady_state_temperatures(balance);
  if (!s.converged()) throw NoSolution("no steady state at phi = " + format_number(phi) + ": " + s.BriefReport());
  return s.temperatures;
}

double mean_T(const theory::Mixture& m, const theory::Temperatures& T) {
  return m.number_fraction(theory::kSmall) * T[0] + m.number_fraction(theory::kLarge) * T[1];
}

}  // namespace

std::vector<CurvePoint> temperature_curve(const ChiBranchModel& model, const theory::Mixture& mixture,
                                          const theory::Restitution& restitution, const theory::Driving& driving,
                                          const std::vector<double>& phis) {
  std::vector<CurvePoint> out;
  for (double phi : phis) {
    if (!(phi > 0 && phi < model.divergence))
      throw ParameterError("phi", phi, "(0, " + format_number(model.divergence) + ") for the " + to_string(model.branch) + " branch model");
    const theory::Temperatures T = solve(mixture, phi, restitution, driving, model.evaluate(phi));
    CurvePoint c{phi, T[0], T[1], mean_T(mixture, T), 0, 0, 0};
    double var[3] = {0, 0, 0};
    for (int p = 0; p < 3; ++p) {
      if (!model.pairs[p].fitted) continue;
      double g[3][2];  // d(T_S, T_L, T) / d parameter k
      for (int k = 0; k < 2; ++k) {
        ChiBranchModel plus = model, minus = model;
        const double h = 1e-6 * std::max(1.0, std::abs(model.pairs[p].parameters[k]));
        plus.pairs[p].parameters[k] += h;
        minus.pairs[p].parameters[k] -= h;
        const auto Tp = solve(mixture, phi, restitution, driving, plus.evaluate(phi));
        const auto Tm = solve(mixture, phi, restitution, driving, minus.evaluate(phi));
        g[0][k] = (Tp[0] - Tm[0]) / (2 * h);
        g[1][k] = (Tp[1] - Tm[1]) / (2 * h);
        g[2][k] = (mean_T(mixture, Tp) - mean_T(mixture, Tm)) / (2 * h);
      }
      const auto& C = model.pairs[p].covariance;
      for (int o = 0; o < 3; ++o) var[o] += g[o][0] * g[o][0] * C[0] + 2 * g[o][0] * g[o][1] * C[1] + g[o][1] * g[o][1] * C[3];
    }
    c.T_S_err = std::sqrt(std::max(0.0, var[0]));
    c.T_L_err = std::sqrt(std::max(0.0, var[1]));
    c.T_err = std::sqrt(std::max(0.0, var[2]));
    out.push_back(c);
  }
  return out;
}

Coexistence coexistence_temperatures(const ChiBranchModel& fluid, const ChiBranchModel& s1,
                                     const theory::Mixture& mixture, const theory::Restitution& restitution,
                                     const theory::Driving& driving, double phi_liq, double phi_sol) {
  if (!(phi_liq < phi_sol)) throw ParameterError("phi-sol", phi_sol, "(phi_liq = " + format_number(phi_liq) + ", 1)");
  Coexistence c;
  c.liquid = temperature_curve(fluid, mixture, restitution, driving, {phi_liq}).front();
  c.crystal = temperature_curve(s1, mixture, restitution, driving, {phi_sol}).front();
  c.difference = c.crystal.T - c.liquid.T;
  c.difference_err = std::hypot(c.crystal.T_err, c.liquid.T_err);
  c.hotter = theory::hotter_phase(c.difference, c.difference_err);
  return c;
}

std::vector<PointComparison> compare_temperatures(const std::vector<MeasuredPoint>& points,
                                                  const theory::Mixture& mixture, const theory::Restitution& restitution,
                                                  const theory::Driving& driving, const ChiProvider& chi) {
  std::vector<PointComparison> out;
  for (const auto& point : points) {
    MeasuredPoint p = point;
    if (chi) p.chi = chi(point, restitution);
    const auto T = solve(mixture, p.phi, restitution, driving, p.chi);
    const double Tm = mean_T(mixture, T);
    out.push_back({p, T[0], T[1], Tm, (p.T - Tm) / Tm});
  }
  return out;
}

FreeParameter parse_free_parameter(const std::string& name) {
  if (name == "alpha") return FreeParameter::alpha;
  if (name == "gamma") return FreeParameter::gamma;
  if (name == "Tb") return FreeParameter::bath_temperature;
  throw ParameterError("free", name, "{alpha, gamma, Tb}");
}
std::string to_string(FreeParameter p) {
  return p == FreeParameter::alpha ? "alpha" : p == FreeParameter::gamma ? "gamma" : "Tb";
}

std::string TemperatureFitSummary::BriefReport() const {
  std::ostringstream out;
  out << "granmix temperature fit: " << report_word(termination);
  for (const auto& p : parameters) out << ", " << p.name << " = " << p.value << " +- " << p.error;
  out << ", chi2/dof = " << reduced_chi2 << " (dof " << dof << ")";
  if (ill_conditioned || rejected) out << " WARNING: " << warning;
  return out.str();
}

namespace {
struct Setup {
  const std::vector<MeasuredPoint>* points;
  const theory::Mixture* mixture;
  theory::Restitution restitution;
  theory::Driving driving;
  std::vector<FreeParameter> free;
  const ChiProvider* chi;
  void apply(const double* x, theory::Restitution& r, theory::Driving& d) const {
    r = restitution;
    d = driving;
    for (size_t k = 0; k < free.size(); ++k) {
      if (free[k] == FreeParameter::alpha) r = theory::Restitution::uniform(x[k]);
      else if (free[k] == FreeParameter::gamma) d.gamma = x[k];
      else d.bath_temperature = x[k];
    }
  }
};

// Residuals (T_theory - T_measured) / error for T_S and T_L of every point.
struct TemperatureResiduals {
  const Setup* setup;
  bool operator()(double const* const* x, double* residuals) const {
    theory::Restitution r;
    theory::Driving d;
    setup->apply(x[0], r, d);
    try {
      size_t k = 0;
      for (const auto& p : *setup->points) {
        const auto T = solve(*setup->mixture, p.phi, r, d, *setup->chi ? (*setup->chi)(p, r) : p.chi);
        residuals[k++] = (T[0] - p.T_S) / p.T_S_err;
        residuals[k++] = (T[1] - p.T_L) / p.T_L_err;
      }
    } catch (const std::exception&) {
      return false;  // outside the physical region: Ceres shortens the step
    }
    return true;
  }
};
}  // namespace

TemperatureFitSummary fit_temperatures(const std::vector<MeasuredPoint>& points, const theory::Mixture& mixture,
                                       const theory::Restitution& restitution, const theory::Driving& driving,
                                       const std::vector<FreeParameter>& free, const ChiProvider& chi) {
  if (free.empty()) throw ParameterError("free", "(none)", "{alpha, gamma, Tb}: at least one");
  const int residuals = static_cast<int>(2 * points.size());
  if (residuals <= static_cast<int>(free.size()))
    throw InputError(std::to_string(points.size()) + " points are too few to fit " + std::to_string(free.size()) +
                     " parameter(s) (need more residuals than parameters)");
  for (const auto& p : points) {
    detail::require_usable_error(p.T_S, p.T_S_err, "T_S_err at phi = " + format_number(p.phi));
    detail::require_usable_error(p.T_L, p.T_L_err, "T_L_err at phi = " + format_number(p.phi));
  }
  Setup setup{&points, &mixture, restitution, driving, free, &chi};
  std::vector<double> x;
  for (auto f : free)
    x.push_back(f == FreeParameter::alpha ? restitution.LS : f == FreeParameter::gamma ? driving.gamma : driving.bath_temperature);
  ceres::Problem problem;
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = 1e-6;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<TemperatureResiduals, ceres::CENTRAL>(
      new TemperatureResiduals{&setup}, ceres::TAKE_OWNERSHIP, nd);
  cost->AddParameterBlock(static_cast<int>(x.size()));
  cost->SetNumResiduals(residuals);
  problem.AddResidualBlock(cost, nullptr, x.data());
  // alpha stays 2e-6 below 1 so that the central differences (step 1e-6 relative) never
  // leave the physical range; starting values are clamped into the bounds.
  constexpr double kAlphaMax = 1.0 - 2e-6;
  for (size_t k = 0; k < free.size(); ++k) {
    const double lo = free[k] == FreeParameter::alpha ? 1e-3 : 1e-9;
    x[k] = std::max(x[k], 2 * lo);
    if (free[k] == FreeParameter::alpha) x[k] = std::min(x[k], kAlphaMax - 1e-6);
    problem.SetParameterLowerBound(x.data(), static_cast<int>(k), lo);
    if (free[k] == FreeParameter::alpha) problem.SetParameterUpperBound(x.data(), static_cast<int>(k), kAlphaMax);
  }
  ceres::Solver::Options so;
  so.logging_type = ceres::SILENT;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.max_num_iterations = 200;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  TemperatureFitSummary s;
  s.termination = detail::termination_of(summary);
  s.chi2 = 2.0 * summary.final_cost;
  s.dof = residuals - static_cast<int>(free.size());
  s.reduced_chi2 = s.chi2 / s.dof;
  s.p_value = chi2_p_value(s.chi2, s.dof);
  s.rejected = s.dof > 0 && s.p_value < kRejectPValue;
  s.error_scale = s.dof > 0 && s.chi2 > s.dof ? std::sqrt(s.reduced_chi2) : 1.0;
  if (s.rejected) {
    std::ostringstream w;
    w << "the data reject the fit: chi2/dof = " << s.reduced_chi2 << " (dof " << s.dof << ", p = " << s.p_value
      << "); the theory at these parameters does not describe the measured temperatures within their errors "
         "(parameter errors scaled by sqrt(chi2/dof) = "
      << s.error_scale << ", but treat the values as biased); ";
    s.warning += w.str();
  }
  setup.apply(x.data(), s.restitution, s.driving);
  std::vector<double> C(free.size() * free.size(), 0.0);
  ceres::Covariance::Options co;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
  if (covariance.Compute(blocks, &problem)) {
    covariance.GetCovarianceBlock(x.data(), x.data(), C.data());
  } else {
    s.ill_conditioned = true;
    s.warning += "covariance is rank deficient (the data do not constrain the free parameters); ";
  }
  const size_t n = free.size();
  for (size_t k = 0; k < n; ++k)
    s.parameters.push_back({to_string(free[k]), x[k], s.error_scale * std::sqrt(std::max(0.0, C[k * n + k]))});
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b) {
      const double corr = C[a * n + b] / std::sqrt(C[a * n + a] * C[b * n + b]);
      if (std::abs(corr) > 0.99) {
        s.ill_conditioned = true;
        s.warning += to_string(free[a]) + " and " + to_string(free[b]) + " are correlated at " + format_number(corr) + "; ";
      }
    }
  for (size_t k = 0; k < n; ++k)
    if (free[k] == FreeParameter::alpha && x[k] >= kAlphaMax - 1e-9) {
      s.warning += "alpha is at its bound 1 (elastic); ";
      s.ill_conditioned = true;
    }
  if (!s.converged()) s.warning += std::string("Ceres: ") + summary.message + "; ";
  s.points = compare_temperatures(points, mixture, s.restitution, s.driving, chi);
  return s;
}

}  // namespace granmix::fitting
