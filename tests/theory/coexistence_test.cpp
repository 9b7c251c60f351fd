// Tests of theory/src/coexistence.cpp: theory-only temperatures of coexisting phases.
#include <catch2/catch.hpp>
#include <cmath>

#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/energy_balance.hpp"
#include "granmix/core/errors.hpp"

using namespace granmix::theory;

TEST_CASE("hotter_phase: one rule, two standard errors", "[coexistence]") {
  CHECK(hotter_phase(0.3, 0.1) == "crystal");
  CHECK(hotter_phase(-0.3, 0.1) == "liquid");
  CHECK(hotter_phase(0.15, 0.1) == "equal within errors");
  CHECK(hotter_phase(0.0, 0.0) == "equal within errors");
}

TEST_CASE("predict_coexistence is two independent steady states", "[coexistence]") {
  Mixture m;
  const Restitution r = Restitution::uniform(0.94);
  const Driving d{DrivingModel::langevin, 1.0, 34.175};
  const auto fluid = make_lens_fluid_chi();
  const auto s1 = make_s1_cell_chi(r);
  const CoexistencePrediction c = predict_coexistence(m, r, d, 0.81, 0.86, *fluid, *s1);
  // Each phase solves Eq. (14) with its own chi: T_i makes F_i vanish.
  for (const PhaseTemperatures* p : {&c.liquid, &c.crystal}) {
    const EnergyBalance b(m, p->phi, r, d, p->chi);
    Temperatures F{};
    b.evaluate({p->T_S, p->T_L}, F, nullptr);
    CHECK(std::abs(F[0]) < 1e-9 * d.bath_temperature);
    CHECK(std::abs(F[1]) < 1e-9 * d.bath_temperature);
    CHECK(p->T == Approx(0.5 * (p->T_S + p->T_L)).epsilon(1e-14));
  }
  CHECK(c.crystal.chi.SS == 0.0);
  CHECK(c.difference == Approx(c.crystal.T - c.liquid.T).epsilon(1e-14));
  // The S1 crystal dissipates less than the fluid next to it (chi_SS = 0, lower chi_LL): hotter.
  CHECK(c.hotter == "crystal");
  CHECK_THROWS_AS(predict_coexistence(m, r, d, 0.86, 0.81, *fluid, *s1), granmix::ParameterError);
  CHECK_THROWS_AS(predict_coexistence(m, r, d, 0.85, 0.9, *fluid, *s1), granmix::ParameterError);  // fluid model < 0.84
}
