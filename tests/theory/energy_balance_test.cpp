// Tests of theory/src/energy_balance.cpp: the collisional loss rates of
// docs/kinetic-theory.md Eq. (12) against a Monte Carlo collision integral,
// conservation laws, the one-component limit and the analytic Jacobian.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "granmix/theory/energy_balance.hpp"
#include "granmix/theory/steady_state.hpp"
#include "granmix/core/errors.hpp"

using namespace granmix::theory;

namespace {

struct Case {
  double q, xs, mass_ratio, alpha_SS, alpha_LS, alpha_LL, phi, T_S, T_L;
  ContactValues chi;
};

// Monte Carlo estimate of dT_i/dt from i-j collisions, straight from the
// collision rule (seed Eq. collrule, docs Eq. 3): sample v_i, v_j from
// Maxwellians at T_i, T_j and the impact direction n uniformly on the circle;
// the rate density is n_j sigma_ij chi_ij |g.n| Theta(-g.n).
struct McEstimate {
  double mean, error;
};
McEstimate monte_carlo_rate(const EnergyBalance& b, int i, int j, const Temperatures& T, long samples,
                            std::uint64_t seed) {
  const Mixture& m = b.mixture();
  const double mi = m.mass(i), mj = m.mass(j);
  const double alpha = b.restitution()(i, j);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
  const double si = std::sqrt(T[i] / mi), sj = std::sqrt(T[j] / mj);
  const double prefactor = b.number_density(j) * m.contact_distance(i, j) * b.contact_values()(i, j) *
                           2.0 * std::numbers::pi;  // the 2 pi turns the angle average into the integral
  double sum = 0.0, sum2 = 0.0;
  for (long k = 0; k < samples; ++k) {
    const double vix = si * gauss(rng), viy = si * gauss(rng);
    const double vjx = sj * gauss(rng), vjy = sj * gauss(rng);
    const double th = angle(rng);
    const double nx = std::cos(th), ny = std::sin(th);
    const double gn = (vix - vjx) * nx + (viy - vjy) * ny;
    double value = 0.0;
    if (gn < 0.0) {
      // Eq. (3) with the Delta model's extra 2 Delta of separating normal velocity (Eq. 40).
      const double A = mj / (mi + mj) * ((1.0 + alpha) * gn - 2.0 * b.driving().delta);
      const double wx = vix - A * nx, wy = viy - A * ny;  // v_i'
      const double dE = 0.5 * mi * (wx * wx + wy * wy - vix * vix - viy * viy);
      value = prefactor * (-gn) * dE;
    }
    sum += value;
    sum2 += value * value;
  }
  const double mean = sum / samples;
  const double var = sum2 / samples - mean * mean;
  return {mean, std::sqrt(var / samples)};
}

EnergyBalance make_balance(const Case& c, double gamma = 1.0, double Tb = 10.0) {
  Mixture m;
  m.size_ratio = c.q;
  m.small_fraction = c.xs;
  m.mass_ratio = c.mass_ratio;
  Driving d;
  d.gamma = gamma;
  d.bath_temperature = Tb;
  return EnergyBalance(m, c.phi, Restitution{c.alpha_SS, c.alpha_LS, c.alpha_LL}, d, c.chi);
}

}  // namespace

TEST_CASE("collisional loss rates agree with a Monte Carlo collision integral", "[energy_balance][physics]") {
  // Unequal masses and temperatures, per-pair restitution, non-additive sigma_LS.
  const Case cases[] = {
      {0.476, 0.5, 0.476 * 0.476, 0.94, 0.94, 0.94, 0.3, 7.0, 11.0, {1.3, 1.7, 2.1}},
      {0.3, 0.7, 0.05, 0.6, 0.8, 0.9, 0.1, 2.0, 0.5, {1.0, 1.0, 1.0}},
      {0.8, 0.2, 1.7, 1.0, 0.7, 0.5, 0.5, 1.0, 4.0, {2.0, 0.5, 3.0}},
  };
  std::uint64_t seed = 12345;
  for (const Case& c : cases) {
    const EnergyBalance b = make_balance(c);
    const Temperatures T{c.T_S, c.T_L};
    for (int i = 0; i < kSpecies; ++i)
      for (int j = 0; j < kSpecies; ++j) {
        const McEstimate mc = monte_carlo_rate(b, i, j, T, 2'000'000, seed++);
        const double analytic = -b.collisional_loss_rate(i, j, T);
        INFO("q=" << c.q << " pair " << i << j << " analytic " << analytic << " MC " << mc.mean << " +- " << mc.error);
        CHECK(std::abs(analytic - mc.mean) < 4.5 * mc.error);
        // The test must be able to see a wrong prefactor (the seed's misprints are
        // factors of 2): the MC error is a few per cent at most.
        if (analytic != 0.0) CHECK(mc.error < 0.05 * std::abs(analytic));
      }
  }
}

TEST_CASE("elastic collisions conserve energy and keep equipartition", "[energy_balance][physics]") {
  const Case c{0.476, 0.4, 0.3, 1.0, 1.0, 1.0, 0.4, 3.0, 8.0, {1.4, 1.9, 2.5}};
  const EnergyBalance b = make_balance(c);
  const Temperatures T{c.T_S, c.T_L};
  // Energy given by L to S equals energy received by S (per unit area).
  const double to_S = b.number_density(kSmall) * b.collisional_loss_rate(kSmall, kLarge, T);
  const double to_L = b.number_density(kLarge) * b.collisional_loss_rate(kLarge, kSmall, T);
  CHECK(to_S + to_L == Approx(0.0).margin(1e-12 * std::abs(to_S)));
  CHECK(to_S < 0.0);  // S is colder: it gains energy, its loss rate is negative
}

TEST_CASE("the cold species gains energy from the hot one", "[energy_balance][physics]") {
  const Case c{0.476, 0.4, 0.3, 1.0, 1.0, 1.0, 0.4, 3.0, 8.0, {1.4, 1.9, 2.5}};
  const EnergyBalance b = make_balance(c);
  CHECK(b.collisional_loss_rate(kSmall, kLarge, {3.0, 8.0}) < 0.0);
  CHECK(b.collisional_loss_rate(kLarge, kSmall, {3.0, 8.0}) > 0.0);
  // At equal temperatures elastic collisions exchange nothing.
  for (int i = 0; i < kSpecies; ++i)
    for (int j = 0; j < kSpecies; ++j) CHECK(b.collisional_loss_rate(i, j, {5.0, 5.0}) == 0.0);
}

TEST_CASE("one-component limit: Enskog collision frequency and zeta = (1 - alpha^2) omega / 2", "[energy_balance][physics]") {
  // Independent published forms for hard disks (d = 2): Enskog collision
  // frequency omega = 2 n sigma chi sqrt(pi T / m) and cooling rate
  // zeta = (1 - alpha^2) omega / d (e.g. van Noije & Ernst, Granular Matter 1, 57 (1998);
  // Brilliantov & Poeschel, Kinetic Theory of Granular Gases (2004), ch. 6).
  for (double alpha : {0.5, 0.8, 0.94, 0.99}) {
    for (double phi : {0.05, 0.4, 0.7}) {
      Mixture m;
      m.size_ratio = 1.0;
      m.small_fraction = 0.0;  // only L present
      const double chi = 1.0 + phi;
      const EnergyBalance b(m, phi, Restitution::uniform(alpha), Driving{}, {chi, chi, chi});
      const double T = 3.7;
      const double n = 4.0 * phi / std::numbers::pi;
      const double omega = 2.0 * n * chi * std::sqrt(std::numbers::pi * T);
      CHECK(b.collision_frequency(kLarge, kLarge, {T, T}) == Approx(omega).epsilon(1e-13));
      const double zeta = (1.0 - alpha * alpha) * omega / 2.0;
      CHECK(b.collisional_loss_rate(kLarge, {T, T}) == Approx(zeta * T).epsilon(1e-13));
    }
  }
}

TEST_CASE("analytic Jacobian matches central finite differences", "[energy_balance]") {
  const Case cases[] = {
      {0.476, 0.5, 0.476 * 0.476, 0.94, 0.94, 0.94, 0.3, 7.0, 11.0, {1.3, 1.7, 2.1}},
      {0.3, 0.7, 0.05, 0.6, 0.8, 0.9, 0.1, 2.0, 0.5, {1.0, 1.0, 1.0}},
      {0.9, 0.1, 2.0, 0.99, 0.5, 0.7, 0.6, 40.0, 0.3, {3.0, 2.0, 5.0}},
  };
  for (const Case& c : cases) {
    for (DrivingModel model : {DrivingModel::langevin, DrivingModel::white_noise}) {
      Mixture m;
      m.size_ratio = c.q;
      m.small_fraction = c.xs;
      m.mass_ratio = c.mass_ratio;
      const EnergyBalance b(m, c.phi, Restitution{c.alpha_SS, c.alpha_LS, c.alpha_LL}, Driving{model, 1.3, 10.0},
                            c.chi);
      const Temperatures T{c.T_S, c.T_L};
      const Jacobian2 J = b.jacobian(T);
      for (int k = 0; k < kSpecies; ++k) {
        const double h = 1e-5 * T[k];
        Temperatures Tp = T, Tm = T;
        Tp[k] += h;
        Tm[k] -= h;
        const Temperatures Fp = b.time_derivative(Tp), Fm = b.time_derivative(Tm);
        for (int i = 0; i < kSpecies; ++i) {
          const double fd = (Fp[i] - Fm[i]) / (2 * h);
          INFO("dF_" << i << "/dT_" << k);
          CHECK(J[i][k] == Approx(fd).epsilon(1e-7).margin(1e-9));
        }
      }
    }
  }
}

TEST_CASE("bath input rates", "[energy_balance]") {
  Mixture m;
  const EnergyBalance lang(m, 0.2, Restitution::uniform(0.9), Driving{DrivingModel::langevin, 2.0, 5.0}, {});
  CHECK(lang.bath_input_rate(kSmall, {3.0, 4.0}) == Approx(2 * 2.0 * (5.0 - 3.0)));
  const EnergyBalance wn(m, 0.2, Restitution::uniform(0.9), Driving{DrivingModel::white_noise, 2.0, 5.0}, {});
  CHECK(wn.bath_input_rate(kLarge, {3.0, 4.0}) == Approx(2 * 2.0 * 5.0));
}

TEST_CASE("Enskog pressure: the contact theorem for elastic disks, Eq. (39)", "[energy_balance][physics]") {
  // One component: Z = 1 + 2 phi chi (the 2D contact theorem, as in Eq. 19).
  Mixture one;
  one.size_ratio = 1.0;
  one.mass_ratio = 1.0;
  const EnergyBalance b1(one, 0.4, Restitution::uniform(1.0), Driving{}, {2.1, 2.1, 2.1});
  CHECK(b1.compressibility_factor({3.0, 3.0}) == Approx(1.0 + 2.0 * 0.4 * 2.1).epsilon(1e-14));
  // Binary, equal temperatures: Z = 1 + (pi n / 2) sum_ij x_i x_j sigma_ij^2 chi_ij (the mixture virial theorem).
  Mixture m;
  const ContactValues chi{1.7, 2.0, 2.4};
  const double phi = 0.5;
  const EnergyBalance b(m, phi, Restitution::uniform(1.0), Driving{}, chi);
  const double n = m.number_density(phi);
  double sum = 0.0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      sum += m.number_fraction(i) * m.number_fraction(j) * std::pow(m.contact_distance(i, j), 2) * chi(i, j);
  CHECK(b.compressibility_factor({5.0, 5.0}) == Approx(1.0 + 0.5 * std::numbers::pi * n * sum).epsilon(1e-14));
  // Inelastic collisions transfer less momentum: (1 + alpha)/2 on the collisional part.
  const EnergyBalance bi(m, phi, Restitution::uniform(0.6), Driving{}, chi);
  CHECK(bi.compressibility_factor({5.0, 5.0}) - 1.0 == Approx(0.8 * (b.compressibility_factor({5.0, 5.0}) - 1.0)).epsilon(1e-14));
  // Per-collision loss times the frequency is the loss rate; the cooling rate sums the pairs.
  const Temperatures T{4.0, 7.0};
  for (int i = 0; i < 2; ++i) {
    double total = 0.0;
    for (int j = 0; j < 2; ++j) {
      CHECK(bi.energy_loss_per_collision(i, j, T) * bi.collision_frequency(i, j, T) ==
            Approx(bi.collisional_loss_rate(i, j, T)).epsilon(1e-13));
      total += bi.collisional_loss_rate(i, j, T);
    }
    CHECK(bi.cooling_rate(i, T) == Approx(total / T[i]).epsilon(1e-14));
  }
}

TEST_CASE("Delta model: loss rates against the Monte Carlo collision integral, Jacobian, limits (Eq. 40)", "[energy_balance][delta]") {
  const Case cases[] = {
      {0.476, 0.5, 0.476 * 0.476, 0.9, 0.8, 0.7, 0.3, 7.0, 11.0, {1.3, 1.7, 2.1}},
      {0.6, 0.3, 2.0, 1.0, 1.0, 1.0, 0.2, 0.5, 2.0, {1.0, 1.0, 1.0}},
  };
  std::uint64_t seed = 777;
  for (const Case& c : cases) {
    Mixture m;
    m.size_ratio = c.q;
    m.small_fraction = c.xs;
    m.mass_ratio = c.mass_ratio;
    Driving d;
    d.gamma = 0.0;
    d.delta = 1.3;
    const EnergyBalance b(m, c.phi, Restitution{c.alpha_SS, c.alpha_LS, c.alpha_LL}, d, c.chi);
    const Temperatures T{c.T_S, c.T_L};
    for (int i = 0; i < kSpecies; ++i)
      for (int j = 0; j < kSpecies; ++j) {
        const McEstimate mc = monte_carlo_rate(b, i, j, T, 2'000'000, seed++);
        const double analytic = -b.collisional_loss_rate(i, j, T);
        INFO("pair " << i << j << " analytic " << analytic << " MC " << mc.mean << " +- " << mc.error);
        CHECK(std::abs(analytic - mc.mean) < 4.5 * mc.error);
        CHECK(mc.error < 0.05 * std::abs(analytic));
      }
    // Analytic Jacobian (Eq. 15 plus the Delta terms) against central differences; the Newton fast path agrees.
    const Jacobian2 J = b.jacobian(T);
    Temperatures F{};
    Jacobian2 Jfast{};
    b.evaluate(T, F, &Jfast);
    const Temperatures F_ref = b.time_derivative(T);
    for (int i = 0; i < 2; ++i) {
      CHECK(F[i] == Approx(F_ref[i]).epsilon(1e-12));
      for (int k = 0; k < 2; ++k) {
        Temperatures up = T, down = T;
        const double h = 1e-6 * T[k];
        up[k] += h, down[k] -= h;
        const double fd = (b.time_derivative(up)[i] - b.time_derivative(down)[i]) / (2 * h);
        CHECK(J[i][k] == Approx(fd).epsilon(1e-6).margin(1e-9));
        CHECK(Jfast[i][k] == Approx(J[i][k]).epsilon(1e-12).margin(1e-12));
      }
    }
  }
  // One component without a bath: T = m Delta^2 y^2 with (1 - a^2) y^2 = sqrt(pi) a y + 1 (Eq. 41).
  Mixture one;
  one.size_ratio = 1.0;
  one.mass_ratio = 1.0;
  for (double a : {0.5, 0.8, 0.95}) {
    Driving d;
    d.gamma = 0.0;
    d.delta = 0.7;
    const EnergyBalance b(one, 0.1, Restitution::uniform(a), d, {1.2, 1.2, 1.2});
    const SteadyStateSummary s = steady_state_temperatures(b);
    REQUIRE(s.converged());
    const double c = std::sqrt(std::numbers::pi) * a;
    const double y = (c + std::sqrt(c * c + 4 * (1 - a * a))) / (2 * (1 - a * a));
    CHECK(s.T_S() == Approx(0.49 * y * y).epsilon(1e-10));
    CHECK(s.T_L() == Approx(0.49 * y * y).epsilon(1e-10));
  }
  // Elastic with no bath: no steady state, said so.
  Driving d;
  d.gamma = 0.0;
  d.delta = 1.0;
  const EnergyBalance elastic(one, 0.1, Restitution::uniform(1.0), d, {1.2, 1.2, 1.2});
  std::string why;
  CHECK_FALSE(elastic.has_steady_state(&why));
  CHECK(why.find("grow without bound") != std::string::npos);
  CHECK_THROWS_AS(steady_state_temperatures(elastic), granmix::NoSolution);
}
