// Tests of fitting/src/profile_fit.cpp: a synthetic two-interface profile.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "granmix/fitting/profile_fit.hpp"
#include "granmix/core/errors.hpp"

using namespace granmix::fitting;

TEST_CASE("tanh profile fit recovers the coexistence densities, even across the box edge", "[fitting][profile]") {
  const double L = 66.0, dx = 2.2;
  for (double offset : {0.0, 40.0}) {  // 40: the slab wraps around the periodic boundary
    std::vector<double> x, phi, err;
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int k = 0; k < 30; ++k) {
      const double xc = (k + 0.5) * dx;
      double u = std::fmod(xc - offset + L, L);
      const double truth = 0.826 + 0.5 * (0.855 - 0.826) * (std::tanh((u - 20) / 1.5) - std::tanh((u - 45) / 1.5));
      x.push_back(xc);
      err.push_back(0.001);
      phi.push_back(truth + 0.001 * g(rng));
    }
    const ProfileFit f = fit_tanh_profile(x, phi, err, L);
    INFO(f.BriefReport());
    CHECK(f.converged());
    CHECK(std::abs(f.phi_liq - 0.826) < 4 * f.phi_liq_err);
    CHECK(std::abs(f.phi_sol - 0.855) < 4 * f.phi_sol_err);
    CHECK(f.phi_sol_err < 0.001);
    CHECK(f.reduced_chi2 == Approx(1.0).margin(0.7));
    CHECK_FALSE(f.width_undetermined);  // a resolved interface: its width is measured
    CHECK(f.warning.empty());
  }
}

TEST_CASE("tanh profile fit says when the interface width is not determined", "[fitting][profile]") {
  // Interfaces sharper than a bin: a step profile, noise-free up to 1e-4. The plateaus are
  // well measured, the width is not (any w well below a bin fits).
  const double L = 66.0, dx = 2.2;
  std::vector<double> x, phi, err;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 30; ++k) {
    const double xc = (k + 0.5) * dx;
    x.push_back(xc);
    err.push_back(1e-4);
    phi.push_back((xc > 20.9 && xc < 45.1 ? 0.855 : 0.826) + 1e-4 * g(rng));  // steps midway between bins
  }
  const ProfileFit f = fit_tanh_profile(x, phi, err, L);
  INFO(f.BriefReport());
  CHECK(std::abs(f.phi_sol - 0.855) < 1e-3);
  CHECK(f.width_undetermined);
  CHECK_THAT(f.warning, Catch::Contains("the interface width is not determined"));
}

TEST_CASE("tanh profile fit refuses profiles without an interface", "[fitting][profile][errors]") {
  std::vector<double> x, phi;
  for (int k = 0; k < 20; ++k) x.push_back(k + 0.5), phi.push_back(0.8);
  CHECK_THROWS_WITH(fit_tanh_profile(x, phi, {}), Catch::Contains("flat"));
  CHECK_THROWS_WITH(fit_tanh_profile({0.5, 1.5}, {0.8, 0.85}, {}), Catch::Contains("too few"));
}
