// Density expansion of the contact values to second order (docs/kinetic-theory.md
// Eqs. 26-28): y_ij(sigma_ij) = 1 + sum_k n_k A_ijk + sum_kl n_k n_l D_ijkl / 2 + O(n^3).
// The second-order term is the sum of the eight labelled two-field-point diagrams of
// the cavity function, integrated here by Gauss-Legendre quadrature over the first
// field point (polar coordinates about a root, so every disk boundary is a
// coordinate line) and an exact area for the second (Green's theorem over the arcs
// bounding an intersection of disks). Deterministic, no Monte Carlo noise.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "granmix/theory/contact_values.hpp"

namespace granmix::theory {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Disk {
  double x, y, r;
};

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the Legendre recurrence).
struct GaussLegendre {
  std::vector<double> node, weight;
  explicit GaussLegendre(int n) : node(n), weight(n) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1, p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-15) break;
      }
      node[i] = z;
      weight[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

// Angular interval of circle `m` lying inside disk `n`: false if none; full if all.
bool arc_inside(const Disk& m, const Disk& n, double* lo, double* hi, bool* full) {
  const double dx = n.x - m.x, dy = n.y - m.y, D = std::hypot(dx, dy);
  *full = false;
  if (D + m.r <= n.r) return *full = true;
  if (D >= m.r + n.r || D + n.r <= m.r) return false;
  const double centre = std::atan2(dy, dx);
  const double half = std::acos(std::clamp((m.r * m.r + D * D - n.r * n.r) / (2.0 * m.r * D), -1.0, 1.0));
  *lo = centre - half, *hi = centre + half;
  return true;
}

// Exact area of the intersection of `count` disks: (1/2) of the boundary integral of
// x dy - y dx over the arcs of each circle that lie inside all the other disks.
double intersection_area(const Disk* disks, int count) {
  double area = 0.0;
  for (int m = 0; m < count; ++m) {
    // Intervals of the circle's angle, as a list on [a, a + 2 pi).
    std::vector<std::pair<double, double>> arcs = {{0.0, kTwoPi}};
    bool empty = false;
    for (int n = 0; n < count && !empty; ++n) {
      if (n == m) continue;
      double lo = 0, hi = 0;
      bool full = false;
      if (!arc_inside(disks[m], disks[n], &lo, &hi, &full)) {
        empty = true;
        break;
      }
      if (full) continue;
      // Intersect every arc with [lo, hi] shifted by multiples of 2 pi.
      std::vector<std::pair<double, double>> kept;
      for (const auto& [a, b] : arcs)
        for (int shift = -2; shift <= 2; ++shift) {
          const double l = std::max(a, lo + shift * kTwoPi), h = std::min(b, hi + shift * kTwoPi);
          if (h > l) kept.push_back({l, h});
        }
      arcs.swap(kept);
      if (arcs.empty()) empty = true;
    }
    if (empty) continue;
    const Disk& c = disks[m];
    for (const auto& [t1, t2] : arcs)
      area += 0.5 * (c.r * c.r * (t2 - t1) + c.x * c.r * (std::sin(t2) - std::sin(t1)) -
                     c.y * c.r * (std::cos(t2) - std::cos(t1)));
  }
  return area;
}

// sum over the eight labelled diagrams of the cavity function's second order with
// field point 3 of species k and 4 of species l, roots i at (0, 0) and j at (d, 0).
// Each f bond is -1 inside the contact distance, so a diagram with e bonds has sign (-1)^e.
double diagram_sum(const Mixture& m, int i, int j, int k, int l, const GaussLegendre& g) {
  const double d = m.contact_distance(i, j);
  const double r1k = m.contact_distance(i, k), r2k = m.contact_distance(j, k);
  const double r1l = m.contact_distance(i, l), r2l = m.contact_distance(j, l), r3l = m.contact_distance(k, l);
  const Disk root1_l{0.0, 0.0, r1l}, root2_l{d, 0.0, r2l};
  const double lens12_l = lens_area(r1l, r2l, d);
  const int n = static_cast<int>(g.node.size());
  double total = 0.0;

  // Point 3 bonded to root 1 only (chains 13-34-42 and 13-34-42-14): polar about root 1.
  // Integrand: -area(D(3) n D(2)) + area(D(1) n D(2) n D(3)).
  // Point 3 bonded to root 2 only (chains 14-43-32 and 14-43-32-24): polar about root 2.
  // Integrand: -area(D(1) n D(3)) + area(D(1) n D(2) n D(3)).
  for (int about = 0; about < 2; ++about) {
    const double cx = about == 0 ? 0.0 : d, R = about == 0 ? r1k : r2k;
    for (int a = 0; a < n; ++a) {
      const double r = 0.5 * R * (g.node[a] + 1.0), wr = 0.5 * R * g.weight[a] * r;
      for (int b = 0; b < n; ++b) {
        // theta on [0, 2 pi) by Gauss-Legendre too (the integrand has kinks, no periodic gain).
        const double t = std::numbers::pi * (g.node[b] + 1.0), wt = std::numbers::pi * g.weight[b];
        const Disk p3{cx + r * std::cos(t), r * std::sin(t), r3l};
        const Disk pair[2] = {p3, about == 0 ? root2_l : root1_l};
        const Disk triple[3] = {root1_l, root2_l, p3};
        total += wr * wt * (-intersection_area(pair, 2) + intersection_area(triple, 3));
      }
    }
  }
  // Point 3 bonded to both roots (13-34-42-23, 14-43-32-13, 13-23-14-24, all five):
  // polar about root 1 with theta limited to |3 - 2| < r2k.
  // Integrand: area(D(2) n D(3)) + area(D(1) n D(3)) + lens12 - area(D(1) n D(2) n D(3)).
  for (int a = 0; a < n; ++a) {
    const double r = 0.5 * r1k * (g.node[a] + 1.0), wr = 0.5 * r1k * g.weight[a] * r;
    if (r <= 0.0) continue;
    // |3 - 2|^2 = r^2 + d^2 - 2 r d cos(theta) < r2k^2.
    const double c = (r * r + d * d - r2k * r2k) / (2.0 * r * d);
    if (c >= 1.0) continue;
    const double theta_max = c <= -1.0 ? std::numbers::pi : std::acos(c);
    for (int b = 0; b < n; ++b) {
      const double t = theta_max * g.node[b], wt = theta_max * g.weight[b];
      const Disk p3{r * std::cos(t), r * std::sin(t), r3l};
      const Disk with2[2] = {root2_l, p3}, with1[2] = {root1_l, p3};
      const Disk triple[3] = {root1_l, root2_l, p3};
      total += wr * wt *
               (intersection_area(with2, 2) + intersection_area(with1, 2) + lens12_l - intersection_area(triple, 3));
    }
  }
  return total;
}

}  // namespace

ContactValues second_order_chi_coefficients(const Mixture& m) {
  m.validate();
  static const GaussLegendre gauss(64);
  double M2 = 0.0;
  for (int k = 0; k < kSpecies; ++k) M2 += m.number_fraction(k) * m.diameter(k) * m.diameter(k);
  const double per_phi = 4.0 / (std::numbers::pi * M2);  // n = per_phi * phi
  auto coefficient = [&](int i, int j) {
    double sum = 0.0;
    for (int k = 0; k < kSpecies; ++k)
      for (int l = 0; l < kSpecies; ++l) {
        const double w = m.number_fraction(k) * m.number_fraction(l);
        if (w > 0.0) sum += w * diagram_sum(m, i, j, k, l, gauss);
      }
    return 0.5 * sum * per_phi * per_phi;  // Eq. (28): the 1/2! of the two labelled field points
  };
  return {coefficient(kSmall, kSmall), coefficient(kSmall, kLarge), coefficient(kLarge, kLarge)};
}

}  // namespace granmix::theory
