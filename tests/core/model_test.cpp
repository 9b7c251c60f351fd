// Tests of core/src/model.cpp: derived quantities, S1 geometry and input validation.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "granmix/core/errors.hpp"
#include "granmix/core/model.hpp"

using namespace granmix;

TEST_CASE("contact distances follow the chosen rule", "[mixture]") {
  Mixture m;
  m.size_ratio = 0.25;
  CHECK(m.contact_distance(kSmall, kLarge) == Approx(0.5));  // sqrt(0.25 * 1)
  m.contact_rule = ContactRule::additive;
  CHECK(m.contact_distance(kLarge, kSmall) == Approx(0.625));
  m.contact_rule = ContactRule::explicit_value;
  m.explicit_sigma_LS = 0.7;
  CHECK(m.contact_distance(kSmall, kLarge) == 0.7);
  CHECK(m.contact_distance(kSmall, kSmall) == 0.25);
  CHECK(m.contact_distance(kLarge, kLarge) == 1.0);
}

TEST_CASE("default masses have equal areal density", "[mixture]") {
  Mixture m;
  m.size_ratio = 0.476;
  CHECK(m.mass(kSmall) == Approx(0.476 * 0.476));
  m.mass_ratio = 0.476 * 0.476 * 0.476;  // spheres
  CHECK(m.mass(kSmall) == Approx(0.107850176));
  CHECK(m.mass(kLarge) == 1.0);
}

TEST_CASE("number density reproduces the area fraction", "[mixture]") {
  Mixture m;
  m.size_ratio = 0.4;
  m.small_fraction = 0.3;
  const double phi = 0.55;
  const double n = m.number_density(phi);
  const double covered = std::numbers::pi / 4 * n * (0.3 * 0.16 + 0.7 * 1.0);
  CHECK(covered == Approx(phi).epsilon(1e-14));
}

TEST_CASE("invalid mixture parameters name the parameter and range", "[mixture][errors]") {
  Mixture m;
  m.size_ratio = 1.5;
  try {
    m.validate();
    FAIL("no exception");
  } catch (const ParameterError& e) {
    CHECK(e.parameter() == "q");
    CHECK(std::string(e.what()) == "q = 1.5 is outside the allowed range (0, 1]");
  }
  m.size_ratio = 0.5;
  m.small_fraction = -0.1;
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("xs = -0.1") && Catch::Contains("[0, 1]"));
  m.small_fraction = 0.5;
  m.mass_ratio = 0.0;
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("mass-ratio"));
  m.mass_ratio.reset();
  m.contact_rule = ContactRule::explicit_value;
  m.explicit_sigma_LS = 0.2;  // below sigma_S
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("sigma-ls"));
  std::string why;
  CHECK_FALSE(m.IsValid(&why));
  CHECK_THAT(why, Catch::Contains("sigma-ls = 0.2"));
}

TEST_CASE("restitution and driving validation", "[mixture][errors]") {
  CHECK_THROWS_WITH(Restitution::uniform(0.0).validate(), Catch::Contains("alpha = 0") && Catch::Contains("(0, 1]"));
  CHECK_THROWS_WITH(Restitution::uniform(1.2).validate(), Catch::Contains("alpha"));
  CHECK_THROWS_WITH((Restitution{0.9, 1.1, 0.9}.validate()), Catch::Contains("alpha-ls = 1.1"));
  CHECK_NOTHROW(Restitution::uniform(1.0).validate());
  Driving d;
  d.bath_temperature = 0.0;
  CHECK_THROWS_WITH(d.validate(), Catch::Contains("Tb = 0") && Catch::Contains("(0, inf)"));
  d.bath_temperature = 1.0;
  d.gamma = -1;
  CHECK_THROWS_WITH(d.validate(), Catch::Contains("gamma = -1"));
  d.gamma = std::nan("");
  CHECK_THROWS_AS(d.validate(), ParameterError);
}

TEST_CASE("S1 geometry: one L and one S per cell, close packing where a pair touches", "[mixture][s1]") {
  Mixture m;  // q = 0.476, sigma_LS = sqrt(q) = 0.6899: sqrt(2) sigma_LS = 0.9757 < 1, so L-L touch first
  const double phi = 0.8;
  const double a = s1_lattice_constant(m, phi);
  // Independent check: the covered area of one cell over its area is phi.
  CHECK(std::numbers::pi / 4 * (1 + m.size_ratio * m.size_ratio) / (a * a) == Approx(phi).epsilon(1e-14));
  auto cp = s1_close_packing(m);
  CHECK(cp.limiting_pair == "LL");
  CHECK(cp.lattice_constant == 1.0);
  CHECK(s1_lattice_constant(m, cp.area_fraction) == Approx(cp.lattice_constant).epsilon(1e-14));
  m.size_ratio = 0.7;  // sqrt(2) sqrt(0.7) = 1.183 > 1: the centred S touches its four L first
  cp = s1_close_packing(m);
  CHECK(cp.limiting_pair == "LS");
  CHECK(cp.lattice_constant == Approx(std::sqrt(2.0 * 0.7)).epsilon(1e-15));
  m.size_ratio = 0.5;  // sqrt(2) sqrt(1/2) = 1: both at once
  CHECK(s1_close_packing(m).limiting_pair == "LL+LS");
}

TEST_CASE("species_counts: round(x_S N), and both species present", "[core][model]") {
  CHECK(granmix::species_counts(0.5, 200) == std::array<std::size_t, 2>{100, 100});
  CHECK(granmix::species_counts(0.0025, 200)[0] == 1);  // a single tracer
  CHECK(granmix::species_counts(0.0, 200) == std::array<std::size_t, 2>{0, 200});  // one component, asked for
  CHECK(granmix::species_counts(1.0, 200) == std::array<std::size_t, 2>{200, 0});
  CHECK_THROWS_WITH(granmix::species_counts(0.001, 200), Catch::Contains("xs = 0.001") &&
                                                            Catch::Contains("[0.0025, 0.9975)") && Catch::Contains("no small disk"));
  CHECK_THROWS_WITH(granmix::species_counts(0.999, 200), Catch::Contains("no large disk"));
  CHECK_THROWS_AS(granmix::species_counts(0.002, 200), granmix::ParameterError);  // round(0.4) = 0
  CHECK_THROWS_AS(granmix::species_counts(1.5, 200), granmix::ParameterError);
}
