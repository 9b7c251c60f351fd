// Tests of sim-lite/src/initial_states.cpp: target densities, no overlaps,
// lattice geometry, XYZ round trip, input errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/simulation.hpp"

using namespace granmix::sim;

TEST_CASE("the fluid start reaches the target area fraction without overlaps", "[sim][init]") {
  ModelParameters m;
  for (double phi : {0.1, 0.5, 0.8}) {
    FluidOptions o;
    o.N = 500;
    o.area_fraction = phi;
    const Configuration c = make_fluid(m, o, 25.0, 3);
    CHECK(c.area_fraction(m) == Approx(phi).epsilon(1e-12));
    CHECK(c.count(kSmall) == 250);
    REQUIRE_NOTHROW(Simulation(m, c, 1));  // the constructor checks every pair
    double ke = 0;
    for (size_t i = 0; i < c.size(); ++i) ke += 0.5 * m.mass(c.species[i]) * (c.vx[i] * c.vx[i] + c.vy[i] * c.vy[i]);
    CHECK(ke / c.size() == Approx(25.0).epsilon(1e-12));
  }
}

TEST_CASE("S1 crystal: lattice constant from phi, close packing limit", "[sim][init]") {
  ModelParameters m;  // q = 0.476, sigma_LS = sqrt(q)
  LatticeOptions o;
  o.N = 800;
  o.area_fraction = 0.86;
  const Configuration c = make_s1_crystal(m, o, 25.0, 1);
  CHECK(c.size() == 800);
  CHECK(c.area_fraction(m) == Approx(0.86).epsilon(1e-12));
  // a_min = max(sigma_L, sqrt(2) sigma_LS) = 1 for q = 0.476: phi_cp = pi (1 + q^2) / 4.
  CHECK(s1_close_packing(m) == Approx(std::numbers::pi * (1 + 0.476 * 0.476) / 4).epsilon(1e-14));
  // Below q = 1/2 (default sigma_LS = sqrt(q)) L-L contact limits: a_min = sigma_L;
  // above it the S-L contact does: a_min = sqrt(2) sigma_LS.
  ModelParameters small, big;
  small.size_ratio = 0.3;
  big.size_ratio = 0.8;
  CHECK(s1_min_lattice_constant(small) == 1.0);
  CHECK(s1_min_lattice_constant(big) == Approx(std::sqrt(2.0 * 0.8)).epsilon(1e-14));
  o.area_fraction = 0.97;
  CHECK_THROWS_WITH(make_s1_crystal(m, o, 25.0, 1), Catch::Contains("phi = 0.97") && Catch::Contains("S1 close packing"));
  o.area_fraction = 0.86;
  o.N = 801;
  CHECK_THROWS_WITH(make_s1_crystal(m, o, 25.0, 1), Catch::Contains("N = 801"));
}

TEST_CASE("slab and hexagonal patches are valid starts", "[sim][init]") {
  ModelParameters m;
  SlabOptions s;
  s.N = 800;
  s.area_fraction = 0.6;
  const Configuration slab = make_slab(m, s, 25.0, 2);
  CHECK(slab.area_fraction(m) == Approx(0.6).epsilon(1e-12));
  CHECK(slab.Lx > 2.0 * slab.Ly);  // elongated (the cell count fixes the exact aspect)
  REQUIRE_NOTHROW(Simulation(m, slab, 1));
  FluidOptions h;
  h.N = 800;
  h.area_fraction = 0.6;
  const Configuration patches = make_hex_patches(m, h, 25.0, 2);
  CHECK(patches.area_fraction(m) == Approx(0.6).epsilon(1e-12));
  REQUIRE_NOTHROW(Simulation(m, patches, 1));
}

TEST_CASE("fluid starts refuse unreachable densities", "[sim][init][errors]") {
  ModelParameters m;
  FluidOptions o;
  o.area_fraction = 0.9;
  CHECK_THROWS_WITH(make_fluid(m, o, 1.0, 1), Catch::Contains("phi = 0.9") && Catch::Contains("[0.001, 0.82]"));
  o.area_fraction = 1e-7;  // the box of 1e7 disk areas per disk outgrew memory (std::bad_alloc)
  CHECK_THROWS_WITH(make_fluid(m, o, 1.0, 1), Catch::Contains("phi = 1e-07") && Catch::Contains("outgrows memory"));
  o.area_fraction = 0.5;
  o.N = 1;
  CHECK_THROWS_WITH(make_fluid(m, o, 1.0, 1), Catch::Contains("N = 1"));
}

TEST_CASE("extended XYZ round trip is exact", "[sim][xyz]") {
  ModelParameters m;
  FluidOptions o;
  o.N = 200;
  o.area_fraction = 0.4;
  const Configuration c = make_fluid(m, o, 2.0, 4);
  const std::string path = "granmix_xyz_roundtrip_test.xyz";
  write_xyz(path, c, m);
  const Configuration r = read_xyz(path, m);
  std::remove(path.c_str());
  CHECK(r.Lx == c.Lx);
  CHECK(r.Ly == c.Ly);
  CHECK(r.species == c.species);
  CHECK(r.x == c.x);
  CHECK(r.vy == c.vy);
}

TEST_CASE("a negative start temperature is refused before any work, never NaN velocities", "[sim][init]") {
  ModelParameters m;
  FluidOptions f;
  f.N = 100;
  CHECK_THROWS_WITH(make_fluid(m, f, -1.0, 1), Catch::Contains("temperature = -1"));
  LatticeOptions l;
  l.N = 100;
  CHECK_THROWS_WITH(make_s1_crystal(m, l, -1.0, 1), Catch::Contains("temperature = -1"));
  const Configuration still = make_fluid(m, f, 0.0, 1);  // T = 0: disks at rest, allowed
  for (double v : still.vx) CHECK(v == 0.0);
}
