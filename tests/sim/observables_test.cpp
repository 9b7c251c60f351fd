// Tests of sim-lite/src/observables.cpp: order parameters on perfect lattices,
// g(r) of an ideal gas.
#include <catch2/catch.hpp>
#include <cmath>

#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/observables.hpp"
#include "random.hpp"

using namespace granmix::sim;

TEST_CASE("perfect S1 crystal: q4 = 1, q6 = 0, F_S1 = 1", "[sim][order]") {
  ModelParameters m;
  LatticeOptions o;
  o.N = 800;
  o.area_fraction = 0.86;
  const Configuration c = make_s1_crystal(m, o, 1.0, 1);
  const BondOrder b = bond_order(c, 1.25);
  CHECK(b.q4 == Approx(1.0).epsilon(1e-12));
  CHECK(b.q6 == Approx(0.0).margin(1e-12));
  CHECK(b.F_S1 == 1.0);
  // A cutoff below a finds no neighbours at all: q4 = 0 (why the cutoff is recorded).
  CHECK(bond_order(c, 0.9).q4 == 0.0);
}

TEST_CASE("hexagonal lattice of large disks: q6 = 1, q4 small", "[sim][order]") {
  Configuration c;
  const int nx = 20, ny = 24;  // rows spaced sqrt(3)/2, periodic when ny is even
  const double d = 1.05;
  c.Lx = nx * d;
  c.Ly = ny * d * std::sqrt(3.0) / 2.0;
  for (int r = 0; r < ny; ++r)
    for (int k = 0; k < nx; ++k) {
      c.species.push_back(kLarge);
      c.x.push_back((k + 0.5 * (r % 2)) * d);
      c.y.push_back(r * d * std::sqrt(3.0) / 2.0);
      c.vx.push_back(0);
      c.vy.push_back(0);
    }
  const BondOrder b = bond_order(c, 1.25);
  CHECK(b.q6 == Approx(1.0).epsilon(1e-12));
  CHECK(b.q4 < 0.5);
  CHECK(b.F_S1 == 0.0);
}

TEST_CASE("ideal-gas positions give g(r) = 1 near contact", "[sim][gr]") {
  // Independent uniform positions: every pair distance is uniform in area, so the
  // contact-histogram estimate must be 1 for every pair (within noise). Overlapping
  // pairs (r < sigma) exist here and must not be counted.
  ModelParameters m;
  ContactHistogram h;
  h.relative_width = 0.05;
  h.bins = 8;
  Configuration ref;
  double snapshots = 0;
  for (int s = 0; s < 40; ++s) {
    Configuration c;
    c.Lx = c.Ly = 40;
    for (int i = 0; i < 2000; ++i) {
      const auto r = granmix::sim::detail::philox(9, granmix::sim::detail::Stream::placement, i, s);
      c.species.push_back(i % 2 ? kLarge : kSmall);
      c.x.push_back(40 * (1 - granmix::sim::detail::uniform01(r.v[0])));
      c.y.push_back(40 * (1 - granmix::sim::detail::uniform01(r.v[1])));
      c.vx.push_back(0);
      c.vy.push_back(0);
    }
    h.add(c, m);
    snapshots += 1;
    ref = c;
  }
  const auto chi = h.contact_values(ref, m, snapshots);
  for (int p = 0; p < 3; ++p) CHECK(chi[p] == Approx(1.0).epsilon(0.15));
}
