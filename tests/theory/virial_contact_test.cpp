// Tests of theory/src/virial_contact.cpp and the lens areas of contact_values.cpp:
// the exact density expansion of chi_ij to second order (docs/kinetic-theory.md Eqs. 26-28).
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "granmix/theory/contact_values.hpp"

using namespace granmix::theory;

namespace {

Mixture mixture(double q, double xs, ContactRule rule) {
  Mixture m;
  m.size_ratio = q;
  m.small_fraction = xs;
  m.contact_rule = rule;
  return m;
}

// Second method: plain Monte Carlo over the two field points of the eight labelled
// diagrams (Eq. 28) and over the one field point of Eq. (26), fixed seed.
struct MonteCarlo {
  ContactValues first, second, first_error, second_error;
};
MonteCarlo monte_carlo(const Mixture& m, int samples) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double M2 = 0;
  for (int k = 0; k < kSpecies; ++k) M2 += m.number_fraction(k) * m.diameter(k) * m.diameter(k);
  const double per_phi = 4.0 / (std::numbers::pi * M2);
  double R = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) R = std::max(R, m.contact_distance(a, b));
  MonteCarlo out;
  double* first[3] = {&out.first.SS, &out.first.LS, &out.first.LL};
  double* second[3] = {&out.second.SS, &out.second.LS, &out.second.LL};
  double* first_err[3] = {&out.first_error.SS, &out.first_error.LS, &out.first_error.LL};
  double* second_err[3] = {&out.second_error.SS, &out.second_error.LS, &out.second_error.LL};
  const int pairs[3][2] = {{kSmall, kSmall}, {kSmall, kLarge}, {kLarge, kLarge}};
  for (int p = 0; p < 3; ++p) {
    const int i = pairs[p][0], j = pairs[p][1];
    const double d = m.contact_distance(i, j);
    const double x0 = -R, x1 = d + R, y0 = -R, y1 = R, area = (x1 - x0) * (y1 - y0);
    double s1 = 0, s1sq = 0, s2 = 0, s2sq = 0;
    for (int n = 0; n < samples; ++n) {
      // Species of the field points drawn with their number fractions.
      const int k = u(rng) < m.small_fraction ? kSmall : kLarge;
      const int l = u(rng) < m.small_fraction ? kSmall : kLarge;
      const double px[5] = {0, 0, d, x0 + (x1 - x0) * u(rng), x0 + (x1 - x0) * u(rng)};
      const double py[5] = {0, 0, 0, y0 + (y1 - y0) * u(rng), y0 + (y1 - y0) * u(rng)};
      const int sp[5] = {0, i, j, k, l};
      auto f = [&](int a, int b) {
        const double s = m.contact_distance(sp[a], sp[b]);
        return (px[a] - px[b]) * (px[a] - px[b]) + (py[a] - py[b]) * (py[a] - py[b]) < s * s ? -1.0 : 0.0;
      };
      const double f13 = f(1, 3), f23 = f(2, 3), f14 = f(1, 4), f24 = f(2, 4), f34 = f(3, 4);
      const double one = area * f13 * f23 * per_phi;
      // The eight labelled diagrams: two chains, four chains with a chord, the
      // rhombus without the 3-4 bond and the complete graph.
      const double graphs = f13 * f34 * f24 + f14 * f34 * f23 + f13 * f34 * f24 * f14 + f13 * f34 * f24 * f23 +
                            f14 * f34 * f23 * f13 + f14 * f34 * f23 * f24 + f13 * f23 * f14 * f24 +
                            f13 * f23 * f14 * f24 * f34;
      const double two = 0.5 * area * area * graphs * per_phi * per_phi;
      s1 += one, s1sq += one * one, s2 += two, s2sq += two * two;
    }
    *first[p] = s1 / samples;
    *second[p] = s2 / samples;
    *first_err[p] = std::sqrt((s1sq / samples - *first[p] * *first[p]) / samples);
    *second_err[p] = std::sqrt((s2sq / samples - *second[p] * *second[p]) / samples);
  }
  return out;
}

}  // namespace

TEST_CASE("lens areas: containment, tangency, equal disks and symmetry", "[chi][virial]") {
  const double pi = std::numbers::pi;
  CHECK(lens_area(1.0, 1.0, 2.0) == 0.0);                      // touching from outside
  CHECK(lens_area(1.0, 0.3, 0.5) == Approx(pi * 0.09));        // the small disk inside
  CHECK(lens_area(1.0, 1.0, 0.0) == Approx(pi));               // identical disks
  // Two unit disks one radius apart: 2 pi/3 - sqrt(3)/2.
  CHECK(lens_area(1.0, 1.0, 1.0) == Approx(2 * pi / 3 - std::sqrt(3.0) / 2).epsilon(1e-14));
  CHECK(lens_area(0.7, 1.2, 1.1) == Approx(lens_area(1.2, 0.7, 1.1)).epsilon(1e-14));
}

TEST_CASE("first-order chi coefficients: exact B3 of hard disks and the additive SPT structure", "[chi][virial]") {
  // One component: chi = 1 + (B3/B2^2) (4/pi) ... = 1 + (8/3 - 2 sqrt(3)/pi) phi + O(phi^2),
  // the exact third virial coefficient of hard disks, B3/B2^2 = 4/3 - sqrt(3)/pi.
  const double exact = 8.0 / 3.0 - 2.0 * std::sqrt(3.0) / std::numbers::pi;
  for (double xs : {0.0, 0.3, 1.0}) {
    const ContactValues c = first_order_chi_coefficients(mixture(1.0, xs, ContactRule::geometric));
    CHECK(c.SS == Approx(exact).epsilon(1e-13));
    CHECK(c.LS == Approx(exact).epsilon(1e-13));
    CHECK(c.LL == Approx(exact).epsilon(1e-13));
  }
  // Non-additivity: a shorter sigma_LS lowers every pair's first-order coefficient.
  const ContactValues add = first_order_chi_coefficients(mixture(0.476, 0.5, ContactRule::additive));
  const ContactValues geo = first_order_chi_coefficients(mixture(0.476, 0.5, ContactRule::geometric));
  CHECK(geo.SS < add.SS);
  CHECK(geo.LS < add.LS);
  CHECK(geo.LL < add.LL);
}

TEST_CASE("second-order chi coefficient of one-component disks is the exact B4", "[chi][virial]") {
  // chi = 1 + (B3/B2) rho + (B4/B2) rho^2 for one component; B4/B2^3 = 2 - 9 sqrt(3)/(2 pi) + 10/pi^2
  // (Rosenbluth & Rosenbluth, J. Chem. Phys. 22, 881 (1954)). In phi: d = 4 B4/B2^3. The
  // quadrature (64 Gauss points per coordinate) is good to 1e-4.
  const double pi = std::numbers::pi;
  const double exact = 4.0 * (2.0 - 9.0 * std::sqrt(3.0) / (2.0 * pi) + 10.0 / (pi * pi));
  const ContactValues d = second_order_chi_coefficients(mixture(1.0, 0.5, ContactRule::geometric));
  CHECK(d.SS == Approx(exact).epsilon(1e-4));
  CHECK(d.LL == Approx(exact).epsilon(1e-4));
}

TEST_CASE("first- and second-order coefficients agree with a Monte Carlo integration of the diagrams", "[chi][virial]") {
  const auto rule = GENERATE(ContactRule::geometric, ContactRule::additive);
  const Mixture m = mixture(0.3, 0.5, rule);
  const ContactValues c = first_order_chi_coefficients(m), d = second_order_chi_coefficients(m);
  const MonteCarlo mc = monte_carlo(m, 400000);
  INFO("rule " << to_string(rule));
  CHECK(std::abs(c.SS - mc.first.SS) < 4 * mc.first_error.SS);
  CHECK(std::abs(c.LS - mc.first.LS) < 4 * mc.first_error.LS);
  CHECK(std::abs(c.LL - mc.first.LL) < 4 * mc.first_error.LL);
  CHECK(std::abs(d.SS - mc.second.SS) < 4 * mc.second_error.SS);
  CHECK(std::abs(d.LS - mc.second.LS) < 4 * mc.second_error.LS);
  CHECK(std::abs(d.LL - mc.second.LL) < 4 * mc.second_error.LL);
}

TEST_CASE("the lens model is exact to second order in phi", "[chi][virial]") {
  const Mixture m = mixture(0.476, 0.25, ContactRule::geometric);
  const auto lens = make_lens_fluid_chi();
  const ContactValues c = first_order_chi_coefficients(m), d = second_order_chi_coefficients(m);
  // (chi - 1 - c phi)/phi^2 -> d as phi -> 0 (the remainder is O(phi)).
  for (double phi : {1e-3, 2e-3}) {
    const ContactValues v = lens->evaluate(m, phi);
    CHECK((v.SS - 1 - c.SS * phi) / (phi * phi) == Approx(d.SS).margin(40 * phi));
    CHECK((v.LS - 1 - c.LS * phi) / (phi * phi) == Approx(d.LS).margin(40 * phi));
    CHECK((v.LL - 1 - c.LL * phi) / (phi * phi) == Approx(d.LL).margin(40 * phi));
  }
}

TEST_CASE("S1 close packing: which pair touches first", "[chi][s1]") {
  const double pi = std::numbers::pi;
  // q = 0.476, sigma_LS = sqrt(q): sqrt(2 q) < 1, the L-L contacts limit; phi_cp = pi (1 + q^2)/4.
  S1ClosePacking cp = s1_close_packing(mixture(0.476, 0.5, ContactRule::geometric));
  CHECK(cp.limiting_pair == "LL");
  CHECK(cp.area_fraction == Approx(0.96335).epsilon(1e-5));
  // q = 0.6 geometric: sqrt(2 q) > 1, the S-L contacts limit: a_cp = sqrt(2 q).
  cp = s1_close_packing(mixture(0.6, 0.5, ContactRule::geometric));
  CHECK(cp.limiting_pair == "LS");
  CHECK(cp.area_fraction == Approx(pi * (1 + 0.36) / (8 * 0.6)).epsilon(1e-14));
  // Additive: S-L limits once sqrt(2) (1 + q)/2 > 1, i.e. q > sqrt(2) - 1.
  CHECK(s1_close_packing(mixture(0.40, 0.5, ContactRule::additive)).limiting_pair == "LL");
  CHECK(s1_close_packing(mixture(0.45, 0.5, ContactRule::additive)).limiting_pair == "LS");
  CHECK(s1_close_packing(mixture(0.5, 0.5, ContactRule::geometric)).limiting_pair == "LL+LS");
}
