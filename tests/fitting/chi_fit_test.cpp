// Tests of fitting/src/chi_fit.cpp: recovery of known branch-model parameters
// from synthetic noisy data, with a coverage check of the reported errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "granmix/fitting/chi_fit.hpp"
#include "granmix/core/errors.hpp"

using namespace granmix;
using namespace granmix::fitting;

namespace {
// Synthetic data from a known model with Gaussian noise of relative size `noise`.
std::vector<ChiPoint> synthetic(const ChiBranchModel& truth, const std::vector<double>& phis, double noise,
                                std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<ChiPoint> data;
  for (double phi : phis) {
    ChiPoint p{phi, {}, {}};
    for (int k = 0; k < 3; ++k) {
      const double chi = truth.chi(k, phi);
      p.error[k] = chi > 0 ? noise * chi : 0.0;
      p.chi[k] = chi > 0 ? chi + p.error[k] * g(rng) : 0.0;
    }
    data.push_back(p);
  }
  return data;
}
}  // namespace

TEST_CASE("fluid branch fit recovers the parameters within its errors (coverage)", "[fitting][chi]") {
  ChiBranchModel truth;
  truth.branch = Branch::fluid;
  truth.divergence = 0.84;
  // Near Henderson-like values: c1 ~ -0.4, c2 ~ 0.1.
  const double c[3][2] = {{-0.30, 0.05}, {-0.35, 0.08}, {-0.42, 0.12}};
  for (int k = 0; k < 3; ++k) truth.pairs[k] = {true, {c[k][0], c[k][1]}, {}, 0, 0};
  const std::vector<double> phis = {0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.62, 0.7, 0.75, 0.8};
  int within1 = 0, within3 = 0, total = 0;
  double reduced = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const ChiFitSummary s = fit_chi_branch(synthetic(truth, phis, 0.02, seed), theory::Mixture{}, {Branch::fluid, 0.84});
    CHECK(s.converged());  // a linear least-squares problem: Ceres converges
    CHECK_THAT(s.BriefReport(), Catch::Contains("CONVERGED"));
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 2; ++j) {
        const double pull = (s.model.pairs[k].parameters[j] - c[k][j]) / s.model.pairs[k].error(j);
        within1 += std::abs(pull) < 1.0;
        within3 += std::abs(pull) < 3.0;
        ++total;
      }
    reduced += s.model.pairs[2].reduced_chi2();
  }
  // Gaussian errors: 68% within 1 sigma, 99.7% within 3; binomial slack for 180 pulls.
  // The errors are scaled up by sqrt(chi2/dof) when that exceeds 1 (Birge ratio, docs/fitting.md
  // §2), which raises the expected 1-sigma coverage at 8 dof to ~72 %: the upper bound allows it.
  CHECK(within1 > 0.55 * total);
  CHECK(within1 < 0.86 * total);
  CHECK(within3 >= 0.97 * total);
  CHECK(reduced / 30 == Approx(1.0).epsilon(0.25));  // chi2/dof ~ 1 for correct errors
}

TEST_CASE("S1 branch fit: free-volume divergence, chi_SS held at zero", "[fitting][chi]") {
  theory::Mixture m;  // q = 0.476: a_min = sigma_L, phi_cp = pi (1 + q^2) / 4
  ChiBranchModel truth;
  truth.branch = Branch::s1;
  truth.divergence = theory::s1_close_packing(m).area_fraction;
  truth.pairs[1] = {true, {0.35, 1.2}, {}, 0, 0};
  truth.pairs[2] = {true, {0.30, 0.8}, {}, 0, 0};
  const std::vector<double> phis = {0.84, 0.85, 0.86, 0.87, 0.88, 0.89, 0.9, 0.91};
  int within3 = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const ChiFitSummary s = fit_chi_branch(synthetic(truth, phis, 0.02, seed), m, {Branch::s1, 0.0});
    CHECK(s.model.divergence == Approx(truth.divergence));
    CHECK_FALSE(s.model.pairs[0].fitted);
    CHECK(s.model.chi(0, 0.87) == 0.0);
    for (int k = 1; k < 3; ++k)
      for (int j = 0; j < 2; ++j) {
        within3 += std::abs(s.model.pairs[k].parameters[j] - truth.pairs[k].parameters[j]) < 3 * s.model.pairs[k].error(j);
        ++total;
      }
  }
  CHECK(within3 >= 0.95 * total);
}

TEST_CASE("chi fits reject unusable data", "[fitting][chi][errors]") {
  theory::Mixture m;
  std::vector<ChiPoint> two = {{0.1, {1, 1, 1}, {0.1, 0.1, 0.1}}, {0.2, {1.2, 1.2, 1.2}, {0.1, 0.1, 0.1}}};
  CHECK_THROWS_WITH(fit_chi_branch(two, m, {Branch::fluid, 0.84}), Catch::Contains("too few"));
  std::vector<ChiPoint> zero_err = {{0.1, {1, 1, 1}, {0, 0.1, 0.1}}, {0.2, {1.2, 1.2, 1.2}, {0.1, 0.1, 0.1}},
                                    {0.3, {1.5, 1.5, 1.5}, {0.1, 0.1, 0.1}}};
  CHECK_THROWS_WITH(fit_chi_branch(zero_err, m, {Branch::fluid, 0.84}), Catch::Contains("chi_SS_err") && Catch::Contains("> 0"));
  std::vector<ChiPoint> dense = {{0.9, {1, 1, 1}, {0.1, 0.1, 0.1}}};
  CHECK_THROWS_WITH(fit_chi_branch(dense, m, {Branch::fluid, 0.84}), Catch::Contains("phi = 0.9"));
  CHECK_THROWS_WITH(parse_branch("liquid"), Catch::Contains("branch = liquid"));
}

TEST_CASE("chi-square p-values: textbook quantiles", "[fitting][quality]") {
  // chi2 quantiles (e.g. Abramowitz & Stegun, Table 26.8): P(chi2_1 >= 3.841) = 0.05,
  // P(chi2_10 >= 23.209) = 0.01, P(chi2_5 >= 4.351) = 0.5.
  CHECK(chi2_p_value(3.841459, 1) == Approx(0.05).epsilon(1e-5));
  CHECK(chi2_p_value(23.209251, 10) == Approx(0.01).epsilon(1e-5));
  CHECK(chi2_p_value(4.351460, 5) == Approx(0.5).epsilon(1e-5));
  CHECK(chi2_p_value(1.0, 0) == 1.0);
}

TEST_CASE("a fit the data reject says so, and its errors are scaled by sqrt(chi2/dof)", "[fitting][quality]") {
  // Data from another form (chi = exp(3 phi), 0.2 % errors) that (F1) cannot follow.
  std::vector<ChiPoint> data;
  for (double phi : {0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.62, 0.7, 0.75, 0.8}) {
    const double chi = std::exp(3 * phi);
    data.push_back({phi, {chi, chi, chi}, {0.002 * chi, 0.002 * chi, 0.002 * chi}});
  }
  const ChiFitSummary bad = fit_chi_branch(data, theory::Mixture{}, {Branch::fluid, 0.84});
  CHECK(bad.rejected);
  const PairFit& f = bad.model.pairs[2];
  CHECK(f.rejected);
  CHECK(f.p_value < 1e-6);
  CHECK(f.error_scale == Approx(std::sqrt(f.reduced_chi2())).epsilon(1e-12));
  CHECK(f.error_scale > 3);
  CHECK_THAT(bad.warning, Catch::Contains("chi_LL: the data reject the (F1) form"));
  CHECK_THAT(bad.BriefReport(), Catch::Contains("WARNING"));

  // Data from the form itself with honest errors: rejected about 1 time in 1000.
  ChiBranchModel truth;
  truth.divergence = 0.84;
  for (int k = 0; k < 3; ++k) truth.pairs[k] = {true, {-0.35, 0.08}, {}, 0, 0};
  int rejected = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed)
    rejected += fit_chi_branch(synthetic(truth, {0.05, 0.2, 0.35, 0.5, 0.6, 0.7, 0.8}, 0.02, seed), theory::Mixture{},
                               {Branch::fluid, 0.84})
                    .rejected;
  CHECK(rejected <= 1);
}

TEST_CASE("100 seeded synthetic sets: the right form is accepted, a wrong one rejected", "[fitting][quality]") {
  // Issue 14's acceptance rule: with known Gaussian noise, data from the (F1) form give p > 0.01 in
  // at least 95 % of the fits (expected: 99 %), and data from another form (exp(3 phi), 1 % noise,
  // which (F1) cannot follow within the noise) give p < 1e-3 in at least 95 %.
  ChiBranchModel truth;
  truth.divergence = 0.84;
  const double c[3][2] = {{-0.30, 0.05}, {-0.35, 0.08}, {-0.42, 0.12}};
  for (int k = 0; k < 3; ++k) truth.pairs[k] = {true, {c[k][0], c[k][1]}, {}, 0, 0};
  const std::vector<double> phis = {0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.62, 0.7, 0.75, 0.8};
  int accepted = 0, fits = 0, rejected_wrong = 0, wrong_fits = 0;
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const ChiFitSummary right = fit_chi_branch(synthetic(truth, phis, 0.02, 1000 + seed), theory::Mixture{}, {Branch::fluid, 0.84});
    for (const PairFit& f : right.model.pairs) accepted += f.p_value > 0.01, ++fits;
    std::vector<ChiPoint> data;
    for (double phi : phis) {
      ChiPoint p{phi, {}, {}};
      for (int k = 0; k < 3; ++k) {
        const double chi = std::exp(3 * phi);
        p.error[k] = 0.01 * chi;
        p.chi[k] = chi + p.error[k] * g(rng);
      }
      data.push_back(p);
    }
    const ChiFitSummary wrong = fit_chi_branch(data, theory::Mixture{}, {Branch::fluid, 0.84});
    for (const PairFit& f : wrong.model.pairs) rejected_wrong += f.p_value < 1e-3, ++wrong_fits;
    if (wrong.rejected) CHECK_THAT(wrong.warning, Catch::Contains("reject"));
  }
  INFO("right form accepted in " << accepted << " of " << fits << ", wrong form rejected in " << rejected_wrong << " of "
                                 << wrong_fits);
  CHECK(accepted >= 0.95 * fits);
  CHECK(rejected_wrong >= 0.95 * wrong_fits);
}
