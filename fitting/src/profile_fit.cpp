#include "granmix/fitting/profile_fit.hpp"

#include "granmix/fitting/chi_fit.hpp"
#include "granmix/core/errors.hpp"
#include "ceres_termination.hpp"
#include "error_bars.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "granmix/core/errors.hpp"

namespace granmix::fitting {
namespace {
struct TanhResidual {
  double x, phi, error;
  template <class T>
  bool operator()(const T* p, T* r) const {
    // p = (phi_liq, phi_sol, x1, x2, w)
    const T w = ceres::abs(p[4]) + T(1e-9);
    const T model = p[0] + (p[1] - p[0]) * T(0.5) * (ceres::tanh((T(x) - p[2]) / w) - ceres::tanh((T(x) - p[3]) / w));
    r[0] = (model - T(phi)) / T(error);
    return true;
  }
};
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
}  // namespace

std::string ProfileFit::BriefReport() const {
  std::ostringstream out;
  out << "granmix tanh profile fit: " << report_word(termination) << ", phi_liq = " << phi_liq << " +- " << phi_liq_err << ", phi_sol = " << phi_sol
      << " +- " << phi_sol_err << ", interfaces at " << x1 << " and " << x2 << ", width " << width << " +- "
      << width_err << ", chi2/dof = " << reduced_chi2;
  if (!warning.empty()) out << " WARNING: " << warning;
  return out.str();
}

ProfileFit fit_tanh_profile(const std::vector<double>& x, const std::vector<double>& phi,
                            const std::vector<double>& phi_err, double box_length) {
  const size_t n = x.size();
  if (phi.size() != n || (!phi_err.empty() && phi_err.size() != n))
    throw InputError("profile: x, phi and phi_err must have the same length");
  if (n < 8) throw InputError("profile: " + std::to_string(n) + " bins are too few for the 5-parameter tanh fit (need >= 8)");
  const double dx = x[1] - x[0];
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(x[k]) || !std::isfinite(phi[k])) throw InputError("profile: row " + std::to_string(k + 1) + " is not finite");
    if (k > 0 && !(x[k] > x[k - 1])) throw InputError("profile: column 'x' must increase (row " + std::to_string(k + 1) + ")");
    if (!phi_err.empty()) detail::require_usable_error(phi[k], phi_err[k], "profile: column 'phi_err' row " + std::to_string(k + 1));
  }
  const double L = box_length > 0 ? box_length : n * dx;
  // Locate the slab: the longest circular run of bins above the mid density, then
  // shift x so that the run sits in the middle of the box (no wrap in the fit).
  const auto [lo, hi] = std::minmax_element(phi.begin(), phi.end());
  const double mid = 0.5 * (*lo + *hi);
  if (!(*hi - *lo > 1e-6)) throw InputError("profile: flat, no slab to fit");
  size_t best_start = 0, best_len = 0;
  for (size_t s = 0; s < n; ++s) {
    if (phi[s] <= mid || phi[(s + n - 1) % n] > mid) continue;  // runs start after a low bin
    size_t len = 0;
    while (len < n && phi[(s + len) % n] > mid) ++len;
    if (len > best_len) best_len = len, best_start = s;
  }
  if (best_len == 0 || best_len == n) throw InputError("profile: no liquid-crystal interface found (single phase?)");
  const double centre = x[best_start] + 0.5 * (best_len - 1) * dx;
  const double shift = 0.5 * L - centre;
  std::vector<double> xs(n);
  for (size_t k = 0; k < n; ++k) xs[k] = std::fmod(std::fmod(x[k] + shift, L) + L, L);
  std::vector<double> high, low;
  for (size_t k = 0; k < n; ++k) (phi[k] > mid ? high : low).push_back(phi[k]);
  double p[5] = {median(low), median(high), 0.5 * L - 0.5 * best_len * dx, 0.5 * L + 0.5 * best_len * dx, 1.0};
  ceres::Problem problem;
  for (size_t k = 0; k < n; ++k)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TanhResidual, 1, 5>(
                                 new TanhResidual{xs[k], phi[k], phi_err.empty() ? 1.0 : phi_err[k]}),
                             nullptr, p);
  ceres::Solver::Options so;
  so.logging_type = ceres::SILENT;
  so.max_num_iterations = 500;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  ProfileFit f;
  f.termination = detail::termination_of(summary);
  f.weighted = !phi_err.empty();
  const int dof = static_cast<int>(n) - 5;
  f.reduced_chi2 = 2.0 * summary.final_cost / dof;
  double C[25] = {0};
  ceres::Covariance::Options co;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{p, p}};
  if (cov.Compute(blocks, &problem)) cov.GetCovarianceBlock(p, p, C);
  else f.termination = Termination::failure;  // no errors to report: say so rather than print zeros
  const double scale = f.weighted ? 1.0 : f.reduced_chi2;  // unweighted: errors from the scatter
  f.phi_liq = p[0], f.phi_liq_err = std::sqrt(std::max(0.0, C[0] * scale));
  f.phi_sol = p[1], f.phi_sol_err = std::sqrt(std::max(0.0, C[6] * scale));
  f.x1 = std::fmod(p[2] - shift + 2 * L, L), f.x2 = std::fmod(p[3] - shift + 2 * L, L);
  f.width = std::abs(p[4]), f.width_err = std::sqrt(std::max(0.0, C[24] * scale));
  // Undetermined: an error as large as the width, or interfaces sharper than half a bin (then
  // any smaller w fits as well and the local curvature's error means nothing).
  if (!(f.width_err < f.width) || f.width < 0.5 * dx) {
    f.width_undetermined = true;
    f.warning += "the interface width is not determined by the data (w = " + format_number(f.width) + " +- " +
                 format_number(f.width_err) + ", bins of " + format_number(dx) +
                 "); phi_liq and phi_sol still come from the plateaus; ";
  }
  if (f.weighted && chi2_p_value(2.0 * summary.final_cost, dof) < kRejectPValue) {
    f.rejected = true;
    f.warning += "the data reject the two-tanh profile: chi2/dof = " + format_number(f.reduced_chi2) + "; ";
  }
  if (!f.converged()) f.warning += "the fit did not converge; ";
  return f;
}

}  // namespace granmix::fitting
