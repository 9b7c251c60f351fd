// Tests of theory/src/transient.cpp: CVODE transients, Haff's law and the
// homogeneous cooling state.
#include <catch2/catch.hpp>
#include <cmath>

#include "granmix/theory/steady_state.hpp"
#include "granmix/theory/transient.hpp"

using namespace granmix::theory;

TEST_CASE("free cooling of one component follows Haff's law", "[transient][physics]") {
  // Haff, J. Fluid Mech. 134, 401 (1983): T(t) = T0 / (1 + zeta0 t / 2)^2 exactly
  // for dT/dt = -zeta(T) T with zeta ~ sqrt(T) (docs Eq. 25).
  Mixture m;
  m.size_ratio = 1.0;
  m.mass_ratio = 1.0;
  const EnergyBalance b(m, 0.3, Restitution::uniform(0.8), Driving{DrivingModel::langevin, 0.0, 1.0}, {1.4, 1.4, 1.4});
  const Temperatures T0{10.0, 10.0};
  const double zeta0 = b.collisional_loss_rate(kLarge, T0) / T0[kLarge];
  std::vector<double> times;
  for (int k = 0; k <= 20; ++k) times.push_back(0.5 * k * k);
  const TemperatureHistory h = integrate_temperatures(b, T0, times);
  REQUIRE(h.success);
  for (size_t k = 0; k < times.size(); ++k) {
    const double expected = haff_temperature(10.0, zeta0, times[k]);
    INFO("t = " << times[k]);
    CHECK(h.temperatures[k][kLarge] == Approx(expected).epsilon(1e-7));
    CHECK(h.temperatures[k][kSmall] == Approx(expected).epsilon(1e-7));
  }
  // Long-time decay is really ~ t^-2 (over 2 decades of T).
  CHECK(h.temperatures.back()[kLarge] < 1e-2 * T0[kLarge]);
}

TEST_CASE("binary free cooling approaches the HCS ratio and Haff's law", "[transient][physics]") {
  Mixture m;  // q = 0.476, equal areal density
  const EnergyBalance b(m, 0.2, Restitution{0.9, 0.8, 0.7}, Driving{DrivingModel::langevin, 0.0, 1.0}, {1.2, 1.3, 1.5});
  const CoolingState hcs = homogeneous_cooling_state(b);
  CHECK(hcs.temperature_ratio > 0.0);
  // The ratio is where both species cool at the same rate (Eq. 23).
  const Temperatures Th{hcs.temperature_ratio, 1.0};
  CHECK(b.collisional_loss_rate(kSmall, Th) / Th[kSmall] ==
        Approx(b.collisional_loss_rate(kLarge, Th) / Th[kLarge]).epsilon(1e-12));
  // Start far from the ratio; CVODE must converge onto it.
  const TemperatureHistory h = integrate_temperatures(b, {10.0, 1.0}, {0.0, 1e3, 1e4});
  REQUIRE(h.success);
  const auto& T = h.temperatures.back();
  CHECK(T[kSmall] / T[kLarge] == Approx(hcs.temperature_ratio).epsilon(1e-5));
  // Started exactly on the HCS ratio, both species follow Haff's law with zeta_L.
  const Temperatures start{4.0 * hcs.temperature_ratio, 4.0};
  const double zeta0 = b.collisional_loss_rate(kLarge, start) / start[kLarge];
  CHECK(zeta0 == Approx(hcs.cooling_coefficient * 2.0).epsilon(1e-12));  // sqrt(T_L = 4) = 2
  const TemperatureHistory on = integrate_temperatures(b, start, {0.0, 3.0, 30.0, 300.0});
  REQUIRE(on.success);
  for (size_t k = 0; k < on.times.size(); ++k) {
    CHECK(on.temperatures[k][kLarge] == Approx(haff_temperature(4.0, zeta0, on.times[k])).epsilon(1e-7));
    CHECK(on.temperatures[k][kSmall] / on.temperatures[k][kLarge] == Approx(hcs.temperature_ratio).epsilon(1e-7));
  }
}

TEST_CASE("after a change of driving the transient relaxes to the new steady state", "[transient][physics]") {
  const SolverKind solver = GENERATE(SolverKind::newton, SolverKind::gsl, SolverKind::kinsol);
  Mixture m;
  const Restitution r = Restitution::uniform(0.94);
  const ContactValues chi{1.8, 2.0, 2.4};
  const EnergyBalance before(m, 0.4, r, Driving{DrivingModel::langevin, 1.0, 5.0}, chi);
  const EnergyBalance after(m, 0.4, r, Driving{DrivingModel::langevin, 1.0, 34.175}, chi);
  SolverOptions o;
  o.solver = solver;
  const SteadyStateSummary s0 = steady_state_temperatures(before, o);
  const SteadyStateSummary s1 = steady_state_temperatures(after, o);
  REQUIRE(s0.converged());
  REQUIRE(s1.converged());
  const TemperatureHistory h = integrate_temperatures(after, s0.temperatures, {0.0, 0.1, 1.0, 50.0});
  REQUIRE(h.success);
  CHECK(h.temperatures[0][kSmall] == s0.T_S());
  CHECK(h.temperatures[1][kLarge] > s0.T_L());  // heating up
  CHECK(h.temperatures.back()[kSmall] == Approx(s1.T_S()).epsilon(1e-8));
  CHECK(h.temperatures.back()[kLarge] == Approx(s1.T_L()).epsilon(1e-8));
}

TEST_CASE("transient input validation", "[transient][errors]") {
  Mixture m;
  const EnergyBalance b(m, 0.3, Restitution::uniform(0.9), Driving{}, {});
  CHECK_THROWS_WITH(integrate_temperatures(b, {-1.0, 1.0}, {1.0}), Catch::Contains("T_S(0) = -1"));
  CHECK_THROWS_WITH(integrate_temperatures(b, {1.0, 1.0}, {2.0, 1.0}), Catch::Contains("time = 1 is outside the allowed range [2, inf): the output times must not decrease"));
}

TEST_CASE("Haff's law refuses a negative temperature, cooling rate or time", "[transient]") {
  CHECK(haff_temperature(16.0, 2.0, 1.0) == Approx(16.0 / 4.0));  // 1 + zeta0 t / 2 = 2
  CHECK_THROWS_WITH(haff_temperature(-1.0, 0.1, 1.0), Catch::Contains("T0 = -1"));
  CHECK_THROWS_WITH(haff_temperature(1.0, -0.1, 1.0), Catch::Contains("zeta0 = -0.1"));
  CHECK_THROWS_WITH(haff_temperature(1.0, 0.1, -100.0), Catch::Contains("t = -100"));
}
