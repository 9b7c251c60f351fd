// Tests of theory/src/sonine.cpp (docs/kinetic-theory.md §8): the collision moments
// against a Monte Carlo collision integral over Gaussian-plus-Sonine distributions,
// the Maxwellian limit (Eq. 12), the one-component results of van Noije and Ernst
// for the cooling and the white-noise-driven state, and exact limits.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_qrng.h>

#include "granmix/theory/sonine.hpp"
#include "granmix/theory/transient.hpp"

using namespace granmix::theory;
using granmix::Mixture;

namespace {

EnergyBalance balance_for(double q, double xs, double mass_ratio, Restitution alpha, double phi, ContactValues chi,
                          Driving driving = {}) {
  Mixture m;
  m.size_ratio = q;
  m.small_fraction = xs;
  m.mass_ratio = mass_ratio;
  return EnergyBalance(m, phi, alpha, driving, chi);
}

// Van Noije & Ernst, Granular Matter 1, 57 (1998), first Sonine approximation in d dimensions:
// cooling a2 = 16(1-a)(1-2a^2) / (9 + 24d - a(41 - 8d) + 30 a^2 (1-a)),
// white noise a2 = 16(1-a)(1-2a^2) / (73 + 56d - 3a(35 + 8d) + 30 a^2 (1-a)); here d = 2.
double vne_cooling(double a) { return 16 * (1 - a) * (1 - 2 * a * a) / (57 - 25 * a + 30 * a * a * (1 - a)); }
double vne_white_noise(double a) { return 16 * (1 - a) * (1 - 2 * a * a) / (185 - 153 * a + 30 * a * a * (1 - a)); }

}  // namespace

TEST_CASE("Sonine moments at a = 0 are the Maxwellian loss rates of Eq. (12)", "[sonine]") {
  const EnergyBalance b = balance_for(0.476, 0.5, 0.476 * 0.476, {0.9, 0.8, 0.7}, 0.3, {1.3, 1.7, 2.1});
  const SonineBalance s(b);
  for (const Temperatures T : {Temperatures{7.0, 11.0}, Temperatures{0.3, 40.0}, Temperatures{25.0, 1.0}})
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        const Temperatures TT = T;
        CHECK(s.collisional_loss_rate(i, j, TT, {0.0, 0.0}) ==
              Approx(b.collisional_loss_rate(i, j, TT)).epsilon(1e-12).margin(1e-12));
        CHECK(s.collision_frequency(i, j, TT, {0.0, 0.0}) == Approx(b.collision_frequency(i, j, TT)).epsilon(1e-12));
      }
}

TEST_CASE("the lambda polynomials reproduce the quadrature between the nodes", "[sonine]") {
  // The fast path (Chebyshev sums, Eq. 33) against the reference path (quadrature at lambda).
  const EnergyBalance b = balance_for(0.476, 0.5, 0.2, {0.6, 0.75, 0.9}, 0.3, {1.0, 1.0, 1.0});
  const SonineBalance s(b);
  const Mixture& m = b.mixture();
  for (const Temperatures T : {Temperatures{1.0, 1.0}, Temperatures{0.01, 3.0}, Temperatures{9.0, 0.02}}) {
    const int i = 0, j = 1;
    const double ti = T[i] / m.mass(i), tj = T[j] / m.mass(j), s2 = ti + tj;
    const PairMoments pm = pair_moments_by_quadrature(m.mass(j) / (m.mass(i) + m.mass(j)) * 1.75, ti / s2);
    const double pref = b.number_density(j) * m.contact_distance(i, j) * b.contact_values()(i, j);
    for (const SonineCoefficients a : {SonineCoefficients{0.1, 0.0}, SonineCoefficients{0.0, -0.07}}) {
      const double direct = pref * std::pow(s2, 2.5) * (pm.fourth.maxwellian + a[i] * pm.fourth.own + a[j] * pm.fourth.partner);
      CHECK(s.fourth_moment_rate(i, j, T, a) == Approx(direct).epsilon(1e-11));
    }
  }
}

namespace {
// Monte Carlo over the Gaussian-plus-Sonine distributions, straight from the collision
// rule (Eq. 3): v_i, v_j from Maxwellians and the impact parameter b uniform in (-1, 1)
// (n at angle asin b from -g, the flux-weighted normal: int dtheta |g.n| Theta(-g.n) h = |g| int db h),
// with the Sonine factors as weights: E_M[k (a_i S_2(c_i^2) + a_j S_2(c_j^2))] is the rate's
// correction over the Maxwellian part (Eq. 12, exact). Randomised quasi-Monte Carlo:
// a Sobol sequence (GSL) under independent random shifts, the error from the shifts' spread.
struct McEstimate {
  double mean, error;
};
McEstimate monte_carlo_correction(const EnergyBalance& b, int i, int j, const Temperatures& T,
                                  const SonineCoefficients& a, int power, int shifts, long points, std::uint64_t seed) {
  const double kappa = 1.6;
  const Mixture& m = b.mixture();
  const double mi = m.mass(i), mj = m.mass(j), alpha = b.restitution()(i, j);
  const double ai = a[i], aj = a[j];
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double si = std::sqrt(T[i] / mi), sj = std::sqrt(T[j] / mj);
  const double prefactor = b.number_density(j) * m.contact_distance(i, j) * b.contact_values()(i, j);
  auto S2 = [](double x) { return 0.5 * x * x - 2.0 * x + 1.0; };
  double sum = 0.0, sum2 = 0.0;
  for (int r = 0; r < shifts; ++r) {
    double shift[5];
    for (double& x : shift) x = uniform(rng);
    gsl_qrng* q = gsl_qrng_alloc(gsl_qrng_sobol, 5);
    double acc = 0.0;
    for (long k = 0; k < points; ++k) {
      double u[5];
      gsl_qrng_get(q, u);
      for (int d = 0; d < 5; ++d) {
        u[d] += shift[d];
        if (u[d] >= 1.0) u[d] -= 1.0;
        if (u[d] <= 0.0) u[d] = 0.5 / static_cast<double>(points);  // keep the inverse CDF finite
      }
      // Importance sampling: normals widened by kappa (the integrand is a polynomial of degree
      // up to 11 times the Gaussians, so its mass sits at 2-3 thermal speeds), reweighted exactly.
      double z[4], iw = 1.0;
      for (int d = 0; d < 4; ++d) {
        z[d] = gsl_cdf_ugaussian_Pinv(u[d]);
        iw *= kappa * std::exp(-0.5 * (kappa * kappa - 1.0) * z[d] * z[d]);
      }
      const double ux = kappa * z[0], uy = kappa * z[1], wx = kappa * z[2], wy = kappa * z[3];
      const double bb = 2.0 * u[4] - 1.0;
      const double vix = si * ux, viy = si * uy, vjx = sj * wx, vjy = sj * wy;
      const double gx = vix - vjx, gy = viy - vjy, g = std::hypot(gx, gy);
      if (!(g > 0.0)) continue;
      const double ex = gx / g, ey = gy / g, cb = std::sqrt(1.0 - bb * bb);
      const double nx = -cb * ex - bb * ey, ny = -cb * ey + bb * ex;  // g.n = -g cos(beta) < 0
      const double gn = gx * nx + gy * ny;
      const double A = mj / (mi + mj) * ((1.0 + alpha) * gn - 2.0 * b.driving().delta);  // Eq. (3), Delta model (Eq. 40)
      const double px = vix - A * nx, py = viy - A * ny;
      const double v2 = vix * vix + viy * viy, p2 = px * px + py * py;
      const double d = power == 2 ? p2 - v2 : p2 * p2 - v2 * v2;
      const double weight = ai * S2(0.5 * (ux * ux + uy * uy)) + aj * S2(0.5 * (wx * wx + wy * wy));
      acc += iw * prefactor * 2.0 * g * d * weight;
    }
    gsl_qrng_free(q);
    const double mean_r = acc / static_cast<double>(points);
    sum += mean_r;
    sum2 += mean_r * mean_r;
  }
  const double mean = sum / shifts;
  return {mean, std::sqrt((sum2 / shifts - mean * mean) / (shifts - 1))};
}
}  // namespace

TEST_CASE("the solver's eliminated residual equals the general path (a_i solved, then Eq. 14)", "[sonine]") {
  // eliminated_time_derivative has a fast path (prefactors folded in, one square root for both
  // cross pairs, tree-shaped sums); stationary_cumulants + time_derivative go pair by pair.
  for (const Driving d : {Driving{DrivingModel::langevin, 1.0, 25.0}, Driving{DrivingModel::langevin, 0.05, 3.0},
                          Driving{DrivingModel::white_noise, 0.7, 25.0}}) {
    const EnergyBalance b = balance_for(0.476, 0.3, 0.2, {0.6, 0.75, 0.9}, 0.4, {1.4, 1.8, 2.3}, d);
    const SonineBalance s(b);
    for (const Temperatures T : {Temperatures{7.0, 11.0}, Temperatures{0.3, 40.0}, Temperatures{25.0, 1.0}}) {
      SonineCoefficients a_fast{};
      const Temperatures F_fast = s.eliminated_time_derivative(T, &a_fast);
      const SonineCoefficients a_ref = s.stationary_cumulants(T);
      const Temperatures F_ref = s.time_derivative(T, a_ref);
      const double scale = std::abs(b.collisional_loss_rate(0, T)) + std::abs(b.collisional_loss_rate(1, T));
      for (int i = 0; i < 2; ++i) {
        INFO("T = (" << T[0] << ", " << T[1] << "), species " << i);
        CHECK(a_fast[i] == Approx(a_ref[i]).epsilon(1e-10).margin(1e-14));  // a 2 x 2 solve, far from steady state
        CHECK(std::abs(F_fast[i] - F_ref[i]) <= 1e-12 * scale);
      }
    }
  }
}

TEST_CASE("Sonine collision moments agree with a Monte Carlo over Gaussian-plus-Sonine distributions", "[sonine][physics]") {
  // Unequal masses and temperatures, per-pair restitution, non-additive sigma_LS.
  const EnergyBalance b = balance_for(0.476, 0.5, 0.3, {0.6, 0.8, 0.9}, 0.3, {1.3, 1.7, 2.1});
  const SonineBalance s(b);
  const Temperatures T = {7.0, 11.0};
  const SonineCoefficients a = {0.08, -0.05};
  std::uint64_t seed = 2024;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int power : {2, 4}) {
        SonineCoefficients a_mc{};  // a self pair: one distribution, weight a_i (S_i + S_j)
        a_mc[i] = a[i];
        a_mc[j] = i == j ? a[i] : a[j];
        const McEstimate mc = monte_carlo_correction(b, i, j, T, a_mc, power, 16, 1L << 17, seed++);
        const double mi = b.mixture().mass(i);
        const double full = power == 2 ? -2.0 / mi * s.collisional_loss_rate(i, j, T, a) : s.fourth_moment_rate(i, j, T, a);
        const double zeroth = power == 2 ? -2.0 / mi * s.collisional_loss_rate(i, j, T, {0, 0}) : s.fourth_moment_rate(i, j, T, {0, 0});
        INFO("pair " << i << j << " power " << power << ": correction " << full - zeroth << " vs MC " << mc.mean << " +- " << mc.error);
        // To 1e-4 of the pair's rate scale omega_ij <v^p>_i (the net rate itself can nearly cancel
        // between heating by the partner and loss), and within 4 standard errors.
        const double theta = T[i] / mi;
        const double scale = s.collision_frequency(i, j, T, {0, 0}) * (power == 2 ? 2.0 * theta : 8.0 * theta * theta);
        CHECK(std::abs(full - zeroth - mc.mean) <= 4.0 * mc.error);
        CHECK(mc.error <= 1e-4 * scale);
      }
}

TEST_CASE("one component: the cooling state's a2 is van Noije-Ernst's", "[sonine][physics]") {
  // q = 1 with equal masses: S and L are the same disks.
  for (double alpha : {0.95, 0.9, 0.8, 0.7, 0.6, 0.5, 0.3}) {
    const EnergyBalance b = balance_for(1.0, 0.5, 1.0, Restitution::uniform(alpha), 0.2, {1.4, 1.4, 1.4},
                                        Driving{granmix::DrivingModel::langevin, 0.0, 1.0});
    const SonineCoolingState c = sonine_homogeneous_cooling_state(b);
    CHECK(c.temperature_ratio == Approx(1.0).epsilon(1e-10));
    CHECK(c.cumulants[0] == Approx(vne_cooling(alpha)).epsilon(1e-9));
    CHECK(c.cumulants[1] == Approx(vne_cooling(alpha)).epsilon(1e-9));
  }
}

TEST_CASE("one component under white noise: a2 is van Noije-Ernst's, T follows from Eq. (14)", "[sonine][physics]") {
  for (double alpha : {0.95, 0.8, 0.6, 0.4}) {
    const EnergyBalance b = balance_for(1.0, 0.5, 1.0, Restitution::uniform(alpha), 0.1, {1.2, 1.2, 1.2},
                                        Driving{granmix::DrivingModel::white_noise, 0.5, 3.0});
    const SonineSummary s = sonine_steady_state(b);
    REQUIRE(s.converged());
    CHECK(s.cumulants[0] == Approx(vne_white_noise(alpha)).epsilon(1e-9));
    CHECK(s.cumulants[1] == Approx(vne_white_noise(alpha)).epsilon(1e-9));
    CHECK(s.T_S() == Approx(s.T_L()).epsilon(1e-12));
  }
}

TEST_CASE("Langevin: elastic collisions give a = 0 and T = T_b, and a weak bath tends to white noise", "[sonine][physics]") {
  const EnergyBalance elastic = balance_for(0.476, 0.5, 0.476 * 0.476, Restitution::uniform(1.0), 0.4, {2.0, 2.3, 2.6},
                                            Driving{granmix::DrivingModel::langevin, 1.0, 25.0});
  const SonineSummary e = sonine_steady_state(elastic);
  REQUIRE(e.converged());
  CHECK(e.T_S() == Approx(25.0).epsilon(1e-12));
  CHECK(e.T_L() == Approx(25.0).epsilon(1e-12));
  CHECK(std::abs(e.cumulants[0]) < 1e-12);
  CHECK(std::abs(e.cumulants[1]) < 1e-12);
  // gamma -> 0 at fixed gamma T_b: the friction term vanishes against the collisions (Eq. 34).
  const double alpha = 0.7;
  const EnergyBalance weak = balance_for(1.0, 0.5, 1.0, Restitution::uniform(alpha), 0.3, {1.5, 1.5, 1.5},
                                         Driving{granmix::DrivingModel::langevin, 1e-6, 1e6});
  const SonineSummary w = sonine_steady_state(weak);
  REQUIRE(w.converged());
  CHECK(w.cumulants[0] == Approx(vne_white_noise(alpha)).epsilon(1e-4));
}

TEST_CASE("binary Sonine steady state: the correction is small and changes sign with 1 - 2 alpha^2", "[sonine][physics]") {
  // Seed's geometry and bath: the Sonine temperatures are within a few per cent of the Maxwellian ones.
  for (double alpha : {0.94, 0.85, 0.6}) {
    const EnergyBalance b = balance_for(0.476, 0.5, 0.476 * 0.476, Restitution::uniform(alpha), 0.3, {1.0, 1.0, 1.0},
                                        Driving{granmix::DrivingModel::langevin, 1.0, 25.0});
    const SonineSummary s = sonine_steady_state(b);
    REQUIRE(s.converged());
    INFO(s.BriefReport());
    for (int i = 0; i < 2; ++i) {
      CHECK(std::abs(s.temperatures[i] / s.maxwellian[i] - 1.0) < 0.03);
      CHECK(std::abs(s.cumulants[i]) < 0.1);
    }
    const Temperatures F = SonineBalance(b).time_derivative(s.temperatures, s.cumulants);
    CHECK(std::abs(F[0]) < 1e-10 * 50.0);
    CHECK(std::abs(F[1]) < 1e-10 * 50.0);
  }
}

TEST_CASE("Delta model: Sonine moments reduce to Eq. (40), match the quadrature and a Monte Carlo", "[sonine][delta]") {
  const EnergyBalance b = balance_for(0.476, 0.5, 0.3, {0.6, 0.8, 0.9}, 0.3, {1.3, 1.7, 2.1},
                                      Driving{granmix::DrivingModel::langevin, 0.0, 1.0, 1.7});
  const SonineBalance s(b);
  const Mixture& m = b.mixture();
  for (const Temperatures T : {Temperatures{7.0, 11.0}, Temperatures{0.3, 4.0}})
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        CHECK(s.collisional_loss_rate(i, j, T, {0.0, 0.0}) == Approx(b.collisional_loss_rate(i, j, T)).epsilon(1e-11).margin(1e-11));
        const double ti = T[i] / m.mass(i), tj = T[j] / m.mass(j), s2 = ti + tj;
        const double mu_ji = m.mass(j) / (m.mass(i) + m.mass(j));
        const double B = 2.0 * mu_ji * 1.7 / std::sqrt(s2);
        const PairMoments pm = pair_moments_by_quadrature(mu_ji * (1.0 + b.restitution()(i, j)), i == j ? 0.5 : ti / s2, B);
        const double pref = b.number_density(j) * m.contact_distance(i, j) * b.contact_values()(i, j);
        const SonineCoefficients a = {0.05, -0.03};
        const double own = a[i], partner = i == j ? a[i] : a[j];
        const double direct = pref * std::pow(s2, 2.5) * (pm.fourth.maxwellian + own * pm.fourth.own + partner * pm.fourth.partner);
        CHECK(s.fourth_moment_rate(i, j, T, a) == Approx(direct).epsilon(1e-10));
      }
  std::uint64_t seed = 99;
  const Temperatures T = {7.0, 11.0};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      SonineCoefficients a_mc{};
      a_mc[i] = 0.08;
      a_mc[j] = i == j ? 0.08 : -0.05;
      const SonineCoefficients a = {i == 0 ? 0.08 : -0.05, i == 0 ? -0.05 : 0.08};
      const McEstimate mc = monte_carlo_correction(b, i, j, T, a_mc, 4, 16, 1L << 16, seed++);
      const double full = s.fourth_moment_rate(i, j, T, i == j ? SonineCoefficients{0.08, 0.08} : a);
      const double zeroth = s.fourth_moment_rate(i, j, T, {0, 0});
      INFO("pair " << i << j << ": correction " << full - zeroth << " vs MC " << mc.mean << " +- " << mc.error);
      CHECK(std::abs(full - zeroth - mc.mean) <= 4.0 * mc.error);
    }
}
