#include "granmix/fitting/chi_fit.hpp"

#include <ceres/ceres.h>
#include <gsl/gsl_cdf.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "granmix/core/errors.hpp"
#include "ceres_termination.hpp"
#include "error_bars.hpp"

namespace granmix::fitting {

std::string to_string(Branch b) { return b == Branch::fluid ? "fluid" : "s1"; }
Branch parse_branch(const std::string& name) {
  if (name == "fluid") return Branch::fluid;
  if (name == "s1") return Branch::s1;
  throw ParameterError("branch", name, "{fluid, s1}");
}

double chi2_p_value(double chi2, int dof) {
  if (dof <= 0 || !(chi2 >= 0)) return 1.0;
  return gsl_cdf_chisq_Q(chi2, static_cast<double>(dof));
}

double PairFit::error(int k) const { return std::sqrt(std::max(0.0, covariance[k * 3])); }


namespace {
// Basis functions: chi = p0 f0(phi) + p1 f1(phi) + offset(phi).
struct Basis {
  double f0, f1, offset;
};
Basis basis(Branch b, double divergence, double phi) {
  if (b == Branch::fluid) {
    const double d = 1.0 - phi / divergence, w = 1.0 / (d * d);
    return {phi * w, phi * phi * w, w};  // (1 + c1 phi + c2 phi^2) / d^2
  }
  return {1.0 / (1.0 - std::sqrt(phi / divergence)), 1.0, 0.0};  // A / (1 - sqrt) + B
}

// Residual (chi_model - chi_measured) / error for one point; the model is
// linear in its parameters, but the cost goes through Ceres for covariances.
struct ChiResidual {
  Basis b;
  double chi, error;
  template <class T>
  bool operator()(const T* p, T* r) const {
    r[0] = (p[0] * b.f0 + p[1] * b.f1 + b.offset - chi) / error;
    return true;
  }
};
}  // namespace

namespace {
// The pair index and phi of a query: pair in {0, 1, 2} (SS, LS, LL), phi in [0, divergence).
void check_query(int pair, double phi, double divergence) {
  if (pair < 0 || pair > 2) throw ParameterError("pair", static_cast<double>(pair), "{0, 1, 2} (SS, LS, LL)");
  if (!std::isfinite(phi) || !(phi >= 0 && phi < divergence))
    throw ParameterError("phi", phi, "[0, " + format_number(divergence) + ") below the branch model's divergence");
}
}  // namespace

double ChiBranchModel::chi(int pair, double phi) const {
  check_query(pair, phi, divergence);
  const PairFit& f = pairs[pair];
  if (!f.fitted) return 0.0;
  const Basis b = basis(branch, divergence, phi);
  return f.parameters[0] * b.f0 + f.parameters[1] * b.f1 + b.offset;
}

std::array<double, 2> ChiBranchModel::gradient(int pair, double phi) const {
  check_query(pair, phi, divergence);
  if (!pairs[pair].fitted) return {0, 0};
  const Basis b = basis(branch, divergence, phi);
  return {b.f0, b.f1};
}

double ChiBranchModel::chi_error(int pair, double phi) const {
  const auto g = gradient(pair, phi);
  const auto& C = pairs[pair].covariance;
  return std::sqrt(std::max(0.0, g[0] * g[0] * C[0] + 2 * g[0] * g[1] * C[1] + g[1] * g[1] * C[3]));
}

theory::ContactValues ChiBranchModel::evaluate(double phi) const {
  return {std::max(0.0, chi(0, phi)), std::max(0.0, chi(1, phi)), std::max(0.0, chi(2, phi))};
}

namespace {
class FittedChiModel final : public theory::ContactValueModel {
 public:
  explicit FittedChiModel(ChiBranchModel m) : m_(std::move(m)) {}
  std::string name() const override { return "fitted-" + to_string(m_.branch); }
  double max_area_fraction(const theory::Mixture&) const override { return m_.divergence; }

 protected:
  theory::ContactValues evaluate_unchecked(const theory::Mixture&, double phi) const override {
    return m_.evaluate(phi);
  }

 private:
  ChiBranchModel m_;
};
}  // namespace

std::unique_ptr<theory::ContactValueModel> ChiBranchModel::as_contact_model() const {
  return std::make_unique<FittedChiModel>(*this);
}

void ChiFitOptions::validate() const {
  require_parameter(divergence >= 0.0 && divergence < 1.0, "divergence", divergence, "[0, 1) (0: the branch default)");
}

bool ChiFitOptions::IsValid(std::string* error) const { return is_valid(*this, error); }

std::string ChiFitSummary::BriefReport() const {
  std::ostringstream out;
  const char* names[3] = {"SS", "LS", "LL"};
  out << "granmix chi fit (" << to_string(model.branch) << ", divergence " << model.divergence
      << "): " << report_word(termination) << ";";
  for (int p = 0; p < 3; ++p) {
    const auto& f = model.pairs[p];
    if (!f.fitted) {
      out << " chi_" << names[p] << " = 0;";
      continue;
    }
    out << " chi_" << names[p] << ": p = (" << f.parameters[0] << " +- " << f.error(0) << ", " << f.parameters[1]
        << " +- " << f.error(1) << "), chi2/dof = " << f.reduced_chi2() << ";";
  }
  if (ill_conditioned || rejected) out << " WARNING: " << warning;
  return out.str();
}

ChiFitSummary fit_chi_branch(const std::vector<ChiPoint>& data, const theory::Mixture& mixture,
                             const ChiFitOptions& options) {
  options.validate();
  ChiFitSummary s;
  s.model.branch = options.branch;
  s.model.divergence = options.divergence > 0 ? options.divergence
                                              : (options.branch == Branch::fluid ? 0.84 : theory::s1_close_packing(mixture).area_fraction);
  const char* names[3] = {"chi_SS", "chi_LS", "chi_LL"};
  for (const auto& d : data)
    if (!(d.phi > 0 && d.phi < s.model.divergence))
      throw InputError("phi = " + format_number(d.phi) + " is outside the model's range (0, " +
                       format_number(s.model.divergence) + ") for the " + to_string(options.branch) + " branch");
  for (int p = 0; p < 3; ++p) {
    PairFit& f = s.model.pairs[p];
    bool all_zero = true;
    for (const auto& d : data) all_zero = all_zero && d.chi[p] == 0.0;
    if (all_zero && options.branch == Branch::s1) continue;  // e.g. S-S in a defect-free S1 crystal
    if (data.size() < 3)
      throw InputError(std::string(names[p]) + ": " + std::to_string(data.size()) +
                       " points are too few for the 2-parameter branch model (need >= 3)");
    // A zero chi with a zero error means "no such contact seen" (e.g. a few S-S
    // contacts at S1 defects elsewhere): give it the pair's smallest nonzero error.
    double floor_error = 0.0;
    for (const auto& d : data)
      if (d.error[p] > 0 && (floor_error == 0.0 || d.error[p] < floor_error)) floor_error = d.error[p];
    ceres::Problem problem;
    double params[2] = {0.0, 0.0};
    if (options.branch == Branch::s1) params[0] = 0.1, params[1] = 1.0;
    for (const auto& d : data) {
      double error = d.error[p];
      if (error == 0.0 && d.chi[p] == 0.0 && floor_error > 0.0) error = floor_error;
      detail::require_usable_error(d.chi[p], error, std::string(names[p]) + "_err at phi = " + format_number(d.phi));
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ChiResidual, 1, 2>(
                                   new ChiResidual{basis(options.branch, s.model.divergence, d.phi), d.chi[p], error}),
                               nullptr, params);
    }
    ceres::Solver::Options so;
    so.logging_type = ceres::SILENT;
    so.function_tolerance = 1e-14;
    so.parameter_tolerance = 1e-14;
    so.gradient_tolerance = 1e-16;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    f.fitted = true;
    f.parameters = {params[0], params[1]};
    if (const Termination t = detail::termination_of(summary); t != Termination::converged) {
      if (s.converged()) s.termination = t;  // the first pair that did not converge
      s.warning += std::string(names[p]) + ": the fit stopped before converging (" + summary.message + "); ";
    }
    f.chi2 = 2.0 * summary.final_cost;
    if (!std::isfinite(f.chi2) || !summary.IsSolutionUsable())
      throw NoSolution(std::string(names[p]) + ": the fit did not reach a usable solution (" + summary.message +
                       "); nothing was fitted");
    f.points = static_cast<int>(data.size());
    const int dof = f.points - 2;
    f.p_value = chi2_p_value(f.chi2, dof);
    f.rejected = dof > 0 && f.p_value < kRejectPValue;
    // Birge ratio: with chi2/dof > 1 the errors are scaled up by sqrt(chi2/dof) (docs §2).
    f.error_scale = dof > 0 && f.chi2 > dof ? std::sqrt(f.chi2 / dof) : 1.0;
    if (f.rejected) {
      s.rejected = true;
      std::ostringstream w;
      w << names[p] << ": the data reject the " << (options.branch == Branch::fluid ? "(F1)" : "(F2)")
        << " form: chi2/dof = " << f.reduced_chi2() << " (dof " << dof << ", p = " << f.p_value
        << "); parameter errors and bands scaled by sqrt(chi2/dof) = " << f.error_scale
        << ", but the form does not describe these points; ";
      s.warning += w.str();
    }
    ceres::Covariance::Options co;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{params, params}};
    if (covariance.Compute(blocks, &problem)) {
      double C[4];
      covariance.GetCovarianceBlock(params, params, C);
      const double k2 = f.error_scale * f.error_scale;
      f.covariance = {C[0] * k2, C[1] * k2, C[2] * k2, C[3] * k2};
      const double corr = C[1] / std::sqrt(C[0] * C[3]);
      if (std::abs(corr) > 0.999) {
        s.ill_conditioned = true;
        s.warning += std::string(names[p]) + ": the two parameters are correlated at " + format_number(corr) +
                     " (individually poorly determined; the fitted curve and its band use the full covariance); ";
      }
    } else {
      s.ill_conditioned = true;
      s.warning += std::string(names[p]) + ": covariance is rank deficient; ";
    }
  }
  return s;
}

}  // namespace granmix::fitting
