// Tests of theory/src/steady_state.cpp and the three solvers behind it
// (newton_solver.cpp, gsl_solver.cpp, kinsol_solver.cpp). Each physics test body
// runs against every solver.
#include <gsl/gsl_poly.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/steady_state.hpp"

using namespace granmix::theory;

namespace {

// Independent one-component solution: 2 gamma (T_b - T) = c T^{3/2} with
// c = sqrt(pi) (1 - alpha^2) n sigma chi / sqrt(m) (docs Eq. 13), i.e. the cubic
// c y^3 + 2 gamma y^2 - 2 gamma T_b = 0 in y = sqrt(T), solved by GSL's closed form.
double one_component_temperature(double phi, double alpha, double chi, double gamma, double Tb) {
  const double n = 4.0 * phi / std::numbers::pi;  // sigma = 1
  const double c = std::sqrt(std::numbers::pi) * (1 - alpha * alpha) * n * chi;
  double roots[3];
  const int count = gsl_poly_solve_cubic(2 * gamma / c, 0.0, -2 * gamma * Tb / c, &roots[0], &roots[1], &roots[2]);
  double y = -1;
  for (int k = count - 1; k >= 0 && y < 0; --k)
    if (roots[k] > 0) y = roots[k];
  // Cardano's formula loses digits when c is tiny (dilute, nearly elastic):
  // polish the root on the same cubic.
  for (int it = 0; it < 4 && y > 0; ++it)
    y -= ((c * y + 2 * gamma) * y * y - 2 * gamma * Tb) / ((3 * c * y + 4 * gamma) * y);
  return y * y;
}

}  // namespace

TEST_CASE("two identical species reproduce the one-component solution", "[steady_state][physics]") {
  const SolverKind solver = GENERATE(SolverKind::newton, SolverKind::gsl, SolverKind::kinsol);
  INFO("solver " << to_string(solver));
  for (double phi : {0.01, 0.2, 0.6}) {
    for (double alpha : {0.5, 0.9, 0.99}) {
      for (double chi : {1.0, 2.5}) {
        Mixture m;
        m.size_ratio = 1.0;
        m.mass_ratio = 1.0;
        m.small_fraction = 0.3;
        const Driving d{DrivingModel::langevin, 1.7, 25.0};
        const EnergyBalance b(m, phi, Restitution::uniform(alpha), d, {chi, chi, chi});
        SolverOptions o;
        o.solver = solver;
        const SteadyStateSummary s = steady_state_temperatures(b, o);
        REQUIRE(s.converged());
        const double T1 = one_component_temperature(phi, alpha, chi, 1.7, 25.0);
        INFO("phi " << phi << " alpha " << alpha << " chi " << chi);
        CHECK(s.T_S() == Approx(T1).epsilon(1e-12));
        CHECK(s.T_L() == Approx(T1).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("alpha = 1 gives T_S = T_L = T_b exactly", "[steady_state][physics]") {
  const SolverKind solver = GENERATE(SolverKind::newton, SolverKind::gsl, SolverKind::kinsol);
  INFO("solver " << to_string(solver));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 25; ++k) {
    Mixture m;
    m.size_ratio = 0.2 + 0.8 * u(rng);
    m.small_fraction = u(rng);
    m.mass_ratio = 0.01 + 3.0 * u(rng);
    m.contact_rule = k % 2 ? ContactRule::geometric : ContactRule::additive;
    const double phi = 0.01 + 0.85 * u(rng);
    const ContactValues chi{10 * u(rng), 10 * u(rng), 10 * u(rng)};
    const double Tb = 0.1 + 50 * u(rng);
    const EnergyBalance b(m, phi, Restitution::uniform(1.0), Driving{DrivingModel::langevin, 0.5 + u(rng), Tb}, chi);
    SolverOptions o;
    o.solver = solver;
    const SteadyStateSummary s = steady_state_temperatures(b, o);
    REQUIRE(s.converged());
    // Equipartition at T_b is an exact root; the solvers land on it to round-off.
    CHECK(s.T_S() == Approx(Tb).epsilon(1e-13));
    CHECK(s.T_L() == Approx(Tb).epsilon(1e-13));
  }
}

TEST_CASE("the three solvers agree to 1e-10 on random state points", "[steady_state][solvers]") {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto newton = make_steady_state_solver(SolverKind::newton);
  auto gsl = make_steady_state_solver(SolverKind::gsl);
  auto kinsol = make_steady_state_solver(SolverKind::kinsol);
  const auto jm = make_jenkins_mancini_chi();
  int points = 0;
  for (int k = 0; k < 400; ++k) {
    Mixture m;
    m.size_ratio = 0.1 + 0.9 * u(rng);
    m.small_fraction = u(rng);
    if (k % 3 == 0) m.mass_ratio = 0.001 + 2.0 * u(rng);
    const double phi = 0.001 + 0.83 * u(rng);
    const ContactValues chi = k % 2 ? jm->evaluate(m, phi) : ContactValues{5 * u(rng), 5 * u(rng), 5 * u(rng)};
    const Restitution r{0.05 + 0.95 * u(rng), 0.05 + 0.95 * u(rng), 0.05 + 0.95 * u(rng)};
    const Driving d{k % 5 == 0 ? DrivingModel::white_noise : DrivingModel::langevin, 0.1 + 3 * u(rng),
                    0.01 + 100 * u(rng)};
    const EnergyBalance b(m, phi, r, d, chi);
    if (!b.has_steady_state()) continue;
    SolverOptions o;
    const SteadyStateSummary a = newton->solve(b, o), g = gsl->solve(b, o), s = kinsol->solve(b, o);
    INFO(a.BriefReport() << "\n" << g.BriefReport() << "\n" << s.BriefReport());
    REQUIRE(a.converged());
    REQUIRE(g.converged());
    REQUIRE(s.converged());
    for (int i = 0; i < kSpecies; ++i) {
      CHECK(a.temperatures[i] > 0.0);
      CHECK(g.temperatures[i] == Approx(a.temperatures[i]).epsilon(1e-10));
      CHECK(s.temperatures[i] == Approx(a.temperatures[i]).epsilon(1e-10));
    }
    // And the point really is a root of Eq. (14).
    const Temperatures F = b.time_derivative(a.temperatures);
    CHECK(std::abs(F[0]) <= 1e-11 * b.input_scale());
    CHECK(std::abs(F[1]) <= 1e-11 * b.input_scale());
    ++points;
  }
  CHECK(points > 350);
}

TEST_CASE("inelastic collisions cool, and the lighter species is colder at equal restitution", "[steady_state][physics]") {
  // Known qualitative result of driven mixtures with a mass-independent energy
  // input per particle (Barrat & Trizac, Granular Matter 4, 57 (2002)): below T_b,
  // decreasing with phi and with inelasticity.
  Mixture m;  // seed parameters: q = 0.476, equal areal mass density
  const auto jm = make_jenkins_mancini_chi();
  double previous = 1e300;
  for (double phi : {0.05, 0.2, 0.4, 0.6, 0.8}) {
    const EnergyBalance b(m, phi, Restitution::uniform(0.94), Driving{}, jm->evaluate(m, phi));
    const SteadyStateSummary s = steady_state_temperatures(b);
    REQUIRE(s.converged());
    CHECK(s.T_L() < 25.0);
    CHECK(s.T_S() < s.T_L());
    CHECK(s.mean_temperature < previous);
    previous = s.mean_temperature;
  }
}

TEST_CASE("no steady state is an error, never a NaN", "[steady_state][errors]") {
  Mixture m;
  const EnergyBalance cooling(m, 0.3, Restitution::uniform(0.9), Driving{DrivingModel::langevin, 0.0, 1.0}, {});
  CHECK_THROWS_WITH(steady_state_temperatures(cooling), Catch::Contains("gamma = 0"));
  const EnergyBalance heating(m, 0.3, Restitution::uniform(1.0), Driving{DrivingModel::white_noise, 1.0, 1.0}, {});
  CHECK_THROWS_WITH(steady_state_temperatures(heating), Catch::Contains("white-noise"));
  SolverOptions bad;
  bad.max_iterations = 0;
  const EnergyBalance ok(m, 0.3, Restitution::uniform(0.9), Driving{}, {});
  CHECK_THROWS_WITH(steady_state_temperatures(ok, bad), Catch::Contains("max_iterations"));
}

TEST_CASE("an iteration limit reports no convergence with a finite last iterate", "[steady_state][errors]") {
  const SolverKind solver = GENERATE(SolverKind::newton, SolverKind::gsl, SolverKind::kinsol);
  Mixture m;
  const EnergyBalance b(m, 0.8, Restitution::uniform(0.3), Driving{DrivingModel::langevin, 1.0, 1000.0},
                        {20, 20, 20});
  SolverOptions o;
  o.solver = solver;
  o.max_iterations = 1;
  o.initial_guess = Temperatures{1e-6, 1e6};  // far away
  const SteadyStateSummary s = make_steady_state_solver(solver)->solve(b, o);
  INFO(s.BriefReport());
  CHECK_FALSE(s.converged());
  CHECK_FALSE(s.message.empty());
  CHECK(std::isfinite(s.T_S()));
  CHECK(std::isfinite(s.T_L()));
  CHECK(s.T_S() > 0);
  // The limit, not a numerical failure, says so in one vocabulary — unless the last iterate also
  // left the representable range (GSL's and KINSOL's first steps from this start do): a failure.
  const bool blew_up = s.message.find("representable range") != std::string::npos;
  CHECK(s.termination == (blew_up ? granmix::Termination::failure : granmix::Termination::no_convergence));
  CHECK_THAT(s.BriefReport(), Catch::Contains(blew_up ? "FAILED" : "NO CONVERGENCE"));
  if (solver == SolverKind::newton) CHECK_FALSE(blew_up);  // its damped step stays representable
}

TEST_CASE("white-noise thermostat: energy input balances dissipation", "[steady_state][physics]") {
  // One component: 2 gamma T_b = sqrt(pi) (1-alpha^2) n chi T^{3/2} (docs Eq. 13).
  Mixture m;
  m.size_ratio = 1.0;
  m.mass_ratio = 1.0;
  const double phi = 0.3, alpha = 0.8, chi = 1.5, gamma = 1.0, Tb = 10.0;
  const EnergyBalance b(m, phi, Restitution::uniform(alpha), Driving{DrivingModel::white_noise, gamma, Tb},
                        {chi, chi, chi});
  const SteadyStateSummary s = steady_state_temperatures(b);
  REQUIRE(s.converged());
  const double c = std::sqrt(std::numbers::pi) * (1 - alpha * alpha) * (4 * phi / std::numbers::pi) * chi;
  CHECK(s.T_L() == Approx(std::pow(2 * gamma * Tb / c, 2.0 / 3.0)).epsilon(1e-12));
}

TEST_CASE("tracer limit: an inelastic tracer in an elastic host reaches the Martin-Piasecki temperature",
          "[steady_state][physics]") {
  // Martin & Piasecki, Europhys. Lett. 46, 613 (1999): a tracer of mass m_t colliding with
  // restitution alpha with host particles of mass m at temperature T (Maxwellian) reaches
  // T_t / T = (1 + alpha) / (2 + (1 - alpha) m / m_t). Check of the limits: a heavy tracer
  // gets (1 + alpha)/2; a light one hitting "walls" gets (m_t/m)(1+alpha)/(1-alpha).
  // Here: x_S -> 0, alpha_LL = 1 (the host stays at T_b), a bath too weak to matter.
  // (A still weaker bath, gamma <~ 1e-6 against O(1) collision rates, makes the residual
  // scale 2 gamma T_b tiny: GSL/KINSOL then stall near 1e-10 and report failure.)
  const SolverKind solver = GENERATE(SolverKind::newton, SolverKind::gsl, SolverKind::kinsol);
  for (double mass_ratio : {0.1, 0.5, 1.0, 3.0}) {
    for (double alpha : {0.5, 0.9}) {
      Mixture m;
      m.small_fraction = 1e-12;  // the host feels the tracer much less than its (weak) bath
      m.mass_ratio = mass_ratio;  // m_t / m
      const EnergyBalance b(m, 0.1, Restitution{alpha, alpha, 1.0}, Driving{DrivingModel::langevin, 1e-4, 25.0},
                            {1.0, 1.0, 1.0});
      SolverOptions o;
      o.solver = solver;
      const SteadyStateSummary s = steady_state_temperatures(b, o);
      INFO(s.BriefReport());
      REQUIRE(s.converged());
      const double expected = (1 + alpha) / (2 + (1 - alpha) / mass_ratio);
      INFO("m_t/m = " << mass_ratio << " alpha = " << alpha);
      // The bath (gamma = 1e-4) perturbs the tracer by ~gamma / (collision rate) ~ 1e-4.
      CHECK(s.T_L() == Approx(25.0).epsilon(1e-5));
      CHECK(s.T_S() / s.T_L() == Approx(expected).epsilon(1e-3));
    }
  }
}

TEST_CASE("no bath: cooling forever, or (elastic) no temperature selected, each said as it is", "[steady_state]") {
  Mixture m;
  std::string why;
  const Driving none{DrivingModel::langevin, 0.0, 25.0};
  CHECK_FALSE(EnergyBalance(m, 0.3, Restitution::uniform(0.9), none, {1.2, 1.3, 1.4}).has_steady_state(&why));
  CHECK(why.find("cools forever") != std::string::npos);
  CHECK_FALSE(EnergyBalance(m, 0.3, Restitution::uniform(1.0), none, {1.2, 1.3, 1.4}).has_steady_state(&why));
  CHECK(why.find("no temperature is selected") != std::string::npos);
  CHECK(why.find("cools") == std::string::npos);
}
