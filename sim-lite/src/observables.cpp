#include "granmix/sim/observables.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

namespace granmix::sim {
namespace {

// A throw-away cell grid over a snapshot (cell side >= reach).
struct Grid {
  int ncx, ncy;
  double wx, wy, Lx, Ly;
  std::vector<std::int32_t> head, next;
  Grid(const Configuration& c, double reach) : Lx(c.Lx), Ly(c.Ly) {
    // A snapshot handed in from outside (Python, a file) is checked before indexing cells.
    if (!(std::isfinite(c.Lx) && std::isfinite(c.Ly) && c.Lx > 0 && c.Ly > 0))
      throw SimulationError("configuration: box " + std::to_string(c.Lx) + " x " + std::to_string(c.Ly) +
                            " is not a finite positive box");
    if (!(std::isfinite(reach) && reach > 0)) throw ParameterError("rc", reach, "(0, inf)");
    if (c.x.size() != c.species.size() || c.y.size() != c.species.size())
      throw SimulationError("configuration: x, y and species have different lengths");
    for (size_t i = 0; i < c.species.size(); ++i) {
      if (!(c.x[i] >= 0 && c.x[i] < c.Lx && c.y[i] >= 0 && c.y[i] < c.Ly))
        throw SimulationError("configuration: particle " + std::to_string(i) + " at (" + std::to_string(c.x[i]) +
                              ", " + std::to_string(c.y[i]) + ") is outside the box [0, Lx) x [0, Ly)");
      if (c.species[i] != kSmall && c.species[i] != kLarge)
        throw SimulationError("configuration: particle " + std::to_string(i) + " has species " +
                              std::to_string(static_cast<int>(c.species[i])) + ", not 0 (S) or 1 (L)");
    }
    ncx = std::max(1, static_cast<int>(c.Lx / reach));
    ncy = std::max(1, static_cast<int>(c.Ly / reach));
    wx = c.Lx / ncx;
    wy = c.Ly / ncy;
    head.assign(static_cast<size_t>(ncx) * ncy, -1);
    next.assign(c.size(), -1);
    for (std::int32_t i = 0; i < static_cast<std::int32_t>(c.size()); ++i) {
      const int cx = std::min(ncx - 1, static_cast<int>(c.x[i] / wx));
      const int cy = std::min(ncy - 1, static_cast<int>(c.y[i] / wy));
      const int cell = cy * ncx + cx;
      next[i] = head[cell];
      head[cell] = i;
    }
  }
  // Calls f(i, j, dx, dy, r2) for each unordered pair closer than reach (j > i).
  template <class F>
  void for_pairs(const Configuration& c, double reach, F&& f) const {
    const double r2max = reach * reach;
    // With fewer than 3 cells in a direction, visit each neighbour cell once.
    const int rx = ncx >= 3 ? 1 : 0, ry = ncy >= 3 ? 1 : 0;
    for (int cy = 0; cy < ncy; ++cy)
      for (int cx = 0; cx < ncx; ++cx)
        for (std::int32_t i = head[cy * ncx + cx]; i >= 0; i = next[i])
          for (int dy = -ry; dy <= ry; ++dy)
            for (int dx = -rx; dx <= rx; ++dx) {
              const int cell = ((cy + dy + ncy) % ncy) * ncx + (cx + dx + ncx) % ncx;
              for (std::int32_t j = head[cell]; j >= 0; j = next[j]) {
                if (j <= i) continue;
                double ddx = c.x[j] - c.x[i], ddy = c.y[j] - c.y[i];
                ddx -= Lx * std::nearbyint(ddx / Lx);
                ddy -= Ly * std::nearbyint(ddy / Ly);
                const double r2 = ddx * ddx + ddy * ddy;
                if (r2 < r2max) f(i, j, ddx, ddy, r2);
              }
            }
  }
};

}  // namespace

BondOrder bond_order(const Configuration& c, double cutoff, double q4_threshold) {
  BondOrder out;
  const size_t n = c.size();
  std::vector<std::complex<double>> psi4(n), psi6(n);
  std::vector<int> neighbours(n, 0);
  std::vector<std::vector<std::int32_t>> large_neighbours(n);
  Grid grid(c, cutoff);
  grid.for_pairs(c, cutoff, [&](std::int32_t i, std::int32_t j, double dx, double dy, double) {
    if (c.species[i] != kLarge || c.species[j] != kLarge) return;  // the seed's rule: L only
    const double theta = std::atan2(dy, dx);
    const std::complex<double> e4 = std::polar(1.0, 4.0 * theta), e6 = std::polar(1.0, 6.0 * theta);
    // theta_ji = theta_ij + pi: e^{4i pi} = e^{6i pi} = 1, the same for both ends.
    psi4[i] += e4, psi4[j] += e4;
    psi6[i] += e6, psi6[j] += e6;
    ++neighbours[i], ++neighbours[j];
    large_neighbours[i].push_back(j);
    large_neighbours[j].push_back(i);
  });
  out.q4_local.assign(n, 0.0);
  std::vector<double> q6_local(n, 0.0);
  size_t NL = 0;
  for (size_t i = 0; i < n; ++i) {
    if (c.species[i] != kLarge) continue;
    ++NL;
    if (neighbours[i] > 0) {
      out.q4_local[i] = std::abs(psi4[i]) / neighbours[i];
      q6_local[i] = std::abs(psi6[i]) / neighbours[i];
    }
    out.q4 += out.q4_local[i];
    out.q6 += q6_local[i];
  }
  if (NL == 0) return out;
  out.q4 /= static_cast<double>(NL);
  out.q6 /= static_cast<double>(NL);
  size_t s1 = 0;
  for (size_t i = 0; i < n; ++i) {
    if (c.species[i] != kLarge || out.q4_local[i] <= q4_threshold) continue;
    int ordered = 0;
    for (auto j : large_neighbours[i]) ordered += out.q4_local[j] > q4_threshold;
    if (ordered >= 3) ++s1;
  }
  out.F_S1 = static_cast<double>(s1) / static_cast<double>(NL);
  return out;
}

double hexatic_order(const Configuration& c, const ModelParameters& model, double relative_cutoff) {
  const size_t n = c.size();
  if (n == 0) return 0.0;
  double cutoff2[3];
  for (int a = 0; a < 2; ++a)
    for (int b = a; b < 2; ++b) {
      const double r = relative_cutoff * model.contact_distance(a, b);
      cutoff2[pair_index(a, b)] = r * r;
    }
  std::vector<std::complex<double>> psi6(n);
  std::vector<int> neighbours(n, 0);
  Grid grid(c, relative_cutoff * model.max_contact_distance());
  grid.for_pairs(c, relative_cutoff * model.max_contact_distance(),
                 [&](std::int32_t i, std::int32_t j, double dx, double dy, double r2) {
                   if (r2 >= cutoff2[pair_index(c.species[i], c.species[j])]) return;
                   // exp(6 i theta) = ((dx + i dy)/r)^6: three complex products instead of atan2 and polar.
                   const std::complex<double> z = std::complex<double>(dx, dy) / std::sqrt(r2), z2 = z * z;
                   const std::complex<double> e6 = z2 * z2 * z2;
                   psi6[i] += e6, psi6[j] += e6;
                   ++neighbours[i], ++neighbours[j];
                 });
  std::complex<double> total = 0.0;
  for (size_t i = 0; i < n; ++i)
    if (neighbours[i] > 0) total += psi6[i] / static_cast<double>(neighbours[i]);
  return std::abs(total) / static_cast<double>(n);
}

void ContactHistogram::clear() {
  for (auto& v : counts) v.assign(static_cast<size_t>(bins), 0.0);
}

void ContactHistogram::add(const ContactHistogram& other) {
  if (counts[0].size() != static_cast<size_t>(bins)) clear();
  for (int p = 0; p < 3; ++p)
    for (size_t k = 0; k < other.counts[p].size() && k < counts[p].size(); ++k) counts[p][k] += other.counts[p][k];
}

void ContactHistogram::add(const Configuration& c, const ModelParameters& model) {
  if (counts[0].size() != static_cast<size_t>(bins)) clear();
  const double reach = model.max_contact_distance() * (1.0 + relative_width * bins) * 1.0001;
  Grid grid(c, reach);
  double sigma[3];
  for (int a = 0; a < 2; ++a)
    for (int b = a; b < 2; ++b) sigma[pair_index(a, b)] = model.contact_distance(a, b);
  grid.for_pairs(c, reach, [&](std::int32_t i, std::int32_t j, double, double, double r2) {
    const int p = pair_index(c.species[i], c.species[j]);
    const double x = (std::sqrt(r2) / sigma[p] - 1.0) / relative_width;
    if (x < 0.0) {
      if (x > -1e-6) counts[p][0] += 1.0;  // round-off at contact: first bin; true overlaps are not counted
      return;
    }
    const int k = static_cast<int>(x);
    if (k < bins) counts[p][k] += 1.0;
  });
}

namespace {
// Unordered pairs of each type in a configuration: N_a (N_a - 1)/2 for a = b, N_a N_b otherwise.
std::array<double, 3> unordered_pairs(const Configuration& ref) {
  const double N[2] = {static_cast<double>(ref.count(kSmall)), static_cast<double>(ref.count(kLarge))};
  std::array<double, 3> pairs{};
  for (int a = 0; a < 2; ++a)
    for (int b = a; b < 2; ++b) pairs[pair_index(a, b)] = a == b ? N[a] * (N[a] - 1.0) / 2.0 : N[a] * N[b];
  return pairs;
}
}  // namespace

std::array<double, 3> ContactHistogram::contact_values(const Configuration& ref, const ModelParameters& model,
                                                       double snapshots) const {
  std::array<double, 3> chi{0, 0, 0};
  if (snapshots <= 0 || counts[0].size() != static_cast<size_t>(bins)) return chi;
  const double area = ref.Lx * ref.Ly;
  const std::array<double, 3> all_pairs = unordered_pairs(ref);
  for (int a = 0; a < 2; ++a)
    for (int b = a; b < 2; ++b) {
      const int p = pair_index(a, b);
      const double pairs = all_pairs[p];
      if (pairs <= 0) continue;
      const double sigma = model.contact_distance(a, b);
      // Quadratic least squares g(r) = c0 + c1 u + c2 u^2, u = (r - sigma)/sigma at bin centres (Eq. S5).
      double S[5] = {0, 0, 0, 0, 0}, T[3] = {0, 0, 0};
      for (int k = 0; k < bins; ++k) {
        const double r0 = sigma * (1.0 + k * relative_width), r1 = sigma * (1.0 + (k + 1) * relative_width);
        const double shell = std::numbers::pi * (r1 * r1 - r0 * r0);
        const double g = counts[p][k] / (snapshots * pairs / area * shell);
        const double u = (k + 0.5) * relative_width;
        double up = 1.0;
        for (int m = 0; m < 5; ++m) {
          S[m] += up;
          if (m < 3) T[m] += g * up;
          up *= u;
        }
      }
      // Solve [S0 S1 S2; S1 S2 S3; S2 S3 S4] c = T by Cramer's rule for c0.
      const double M[3][3] = {{S[0], S[1], S[2]}, {S[1], S[2], S[3]}, {S[2], S[3], S[4]}};
      auto det3 = [](const double A[3][3]) {
        return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
               A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
      };
      const double D = det3(M);
      double M0[3][3] = {{T[0], S[1], S[2]}, {T[1], S[2], S[3]}, {T[2], S[3], S[4]}};
      chi[p] = D != 0.0 ? std::max(0.0, det3(M0) / D) : 0.0;
    }
  return chi;
}

namespace {
// Free-flight time to contact of a pair at separation (dx, dy) with relative velocity (du, dv)
// (j relative to i), or -1 if it separates, misses or overlaps already (*overlap set).
double contact_time(double dx, double dy, double du, double dv, double sigma, bool* overlap) {
  const double r2 = dx * dx + dy * dy, s2 = sigma * sigma;
  if (r2 < s2) {
    *overlap = true;
    return -1.0;
  }
  const double b = dx * du + dy * dv;
  if (b >= 0.0) return -1.0;
  const double v2 = du * du + dv * dv;
  const double disc = b * b - v2 * (r2 - s2);
  if (disc < 0.0) return -1.0;
  return (r2 - s2) / (-b + std::sqrt(disc));  // the smaller root, without cancellation
}

double max_speed(const Configuration& c) {
  double v2 = 0.0;
  for (size_t i = 0; i < c.size(); ++i) v2 = std::max(v2, c.vx[i] * c.vx[i] + c.vy[i] * c.vy[i]);
  return std::sqrt(v2);
}

// Calls f(pair type, t) for every pair reaching contact within `horizon`.
template <class F>
void for_approaches(const Configuration& c, const ModelParameters& model, double horizon, double* overlapping, F&& f) {
  if (c.vx.size() != c.size() || c.vy.size() != c.size())
    throw SimulationError("configuration: velocities and positions have different lengths");
  const double vmax = max_speed(c);
  if (!(vmax > 0.0) || !(horizon > 0.0)) return;
  if (!std::isfinite(vmax)) throw SimulationError("configuration: a non-finite velocity");
  const double reach = model.max_contact_distance() + 2.0 * vmax * horizon;
  const Grid grid(c, reach);
  double sigma[3];
  for (int a = 0; a < 2; ++a)
    for (int b = a; b < 2; ++b) sigma[pair_index(a, b)] = model.contact_distance(a, b);
  grid.for_pairs(c, reach, [&](std::int32_t i, std::int32_t j, double dx, double dy, double) {
    const int p = pair_index(c.species[i], c.species[j]);
    bool overlap = false;
    const double t = contact_time(dx, dy, c.vx[j] - c.vx[i], c.vy[j] - c.vy[i], sigma[p], &overlap);
    if (overlap && overlapping) *overlapping += 1.0;
    if (t >= 0.0 && t <= horizon) f(p, t);
  });
}
}  // namespace

double collision_route_chi(double collisions, double duration, int a, int b, const double (&N)[2], double area,
                           const double (&T)[2], const ModelParameters& m) {
  const double nb = (N[b] - (a == b ? 1.0 : 0.0)) / area;
  if (!(N[a] > 0 && nb > 0 && T[a] > 0 && T[b] > 0)) return 0.0;
  const double omega = collisions * (a == b ? 2.0 : 1.0) / (N[a] * duration);
  const double s = std::sqrt(T[a] / m.mass(a) + T[b] / m.mass(b));
  return omega / (2.0 * nb * m.contact_distance(a, b) * std::sqrt(0.5 * std::numbers::pi) * s);
}

double approach_horizon(const Configuration& c, const ModelParameters& model, double per_particle) {
  // Candidate times within a generous trial horizon (1 % of sigma_L at the fastest speed... grown
  // until enough pairs are in it), then the time by which per_particle * N of them have met.
  const double vmax = max_speed(c);
  if (!(vmax > 0.0) || c.size() < 2) return 0.0;
  const std::size_t wanted = std::max<std::size_t>(1, static_cast<std::size_t>(per_particle * static_cast<double>(c.size())));
  for (double trial = 0.01 * model.diameter(kLarge) / vmax; trial < 1e3 * model.diameter(kLarge) / vmax; trial *= 4.0) {
    std::vector<double> times;
    for_approaches(c, model, trial, nullptr, [&](int, double t) { times.push_back(t); });
    if (times.size() >= wanted) {
      std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(wanted - 1), times.end());
      return times[wanted - 1];
    }
  }
  return 0.0;
}

void ApproachCounts::add(const Configuration& c, const ModelParameters& model) {
  if (!(tau > 0.0 && std::isfinite(tau))) throw ParameterError("tau", tau, "(0, inf)");
  frames += 1.0;
  for_approaches(c, model, kHorizons * tau, &overlapping, [&](int p, double t) {
    const int k = std::min(kHorizons - 1, static_cast<int>(t / tau));
    counts[p][k] += 1.0;
  });
}

std::array<double, 3> ApproachCounts::chi(const Configuration& ref, const ModelParameters& model, double T_S, double T_L) const {
  std::array<double, 3> out;
  out.fill(std::numeric_limits<double>::quiet_NaN());
  if (!(frames > 0 && tau > 0)) return out;
  const double area = ref.Lx * ref.Ly;
  const double N[2] = {static_cast<double>(ref.count(kSmall)), static_cast<double>(ref.count(kLarge))};
  const double T[2] = {T_S, T_L};
  for (int a = 0; a < 2; ++a)
    for (int b = a; b < 2; ++b) {
      const int p = pair_index(a, b);
      if (N[a] <= 0 || N[b] - (a == b ? 1.0 : 0.0) <= 0) continue;
      // chi (Eq. S4) at the horizons k tau, and the least-squares line through them at tau = 0.
      double x_mean = 0, y_mean = 0, sxy = 0, sxx = 0, cumulative = 0, y[kHorizons];
      for (int k = 0; k < kHorizons; ++k) {
        cumulative += counts[p][k];
        y[k] = collision_route_chi(cumulative, frames * (k + 1) * tau, a, b, N, area, T, model);
        x_mean += (k + 1.0) / kHorizons, y_mean += y[k] / kHorizons;
      }
      if (!(cumulative > 0)) continue;
      for (int k = 0; k < kHorizons; ++k) sxy += (k + 1 - x_mean) * (y[k] - y_mean), sxx += (k + 1 - x_mean) * (k + 1 - x_mean);
      out[p] = y_mean - sxy / sxx * x_mean;
    }
  return out;
}

double slab_centring_shift(const Configuration& c, const BondOrder& order, double threshold) {
  double sx = 0, sy = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.species[i] != kLarge || order.q4_local[i] <= threshold) continue;
    const double theta = 2.0 * std::numbers::pi * c.x[i] / c.Lx;
    sx += std::cos(theta);
    sy += std::sin(theta);
  }
  if (sx == 0.0 && sy == 0.0) return 0.0;
  const double centre = c.Lx * std::atan2(sy, sx) / (2.0 * std::numbers::pi);  // circular mean
  return 0.5 * c.Lx - centre;
}

void ProfileAccumulator::add(const Configuration& c, const ModelParameters& model, const BondOrder& order, double shift) {
  if (bins == 0) {
    bins = std::max(1, static_cast<int>(std::lround(c.Lx / bin_width)));
    width = c.Lx / bins;
    for (auto* v : {&covered, &count_S, &count_L, &q4_sum, &kinetic_S, &kinetic_L}) v->assign(bins, 0.0);
  }
  for (size_t i = 0; i < c.size(); ++i) {
    double x = std::fmod(c.x[i] + shift, c.Lx);
    if (x < 0) x += c.Lx;
    const int k = std::min(bins - 1, static_cast<int>(x / width));
    const int s = c.species[i];
    const double d = model.diameter(s);
    covered[k] += 0.25 * std::numbers::pi * d * d;  // centre-based binning
    const double ke = 0.5 * model.mass(s) * (c.vx[i] * c.vx[i] + c.vy[i] * c.vy[i]);
    if (s == kSmall) {
      count_S[k] += 1;
      kinetic_S[k] += ke;
    } else {
      count_L[k] += 1;
      kinetic_L[k] += ke;
      q4_sum[k] += order.q4_local[i];
    }
  }
  snapshots += 1;
}

Profiles ProfileAccumulator::result(double Ly) const {
  Profiles r;
  for (int k = 0; k < bins; ++k) {
    r.x.push_back((k + 0.5) * width);
    r.phi.push_back(snapshots > 0 ? covered[k] / (snapshots * width * Ly) : 0.0);
    const double n = count_S[k] + count_L[k];
    r.x_S.push_back(n > 0 ? count_S[k] / n : 0.0);
    r.q4.push_back(count_L[k] > 0 ? q4_sum[k] / count_L[k] : 0.0);
    r.T_S.push_back(count_S[k] > 0 ? kinetic_S[k] / count_S[k] : 0.0);
    r.T_L.push_back(count_L[k] > 0 ? kinetic_L[k] / count_L[k] : 0.0);
  }
  return r;
}

void PairDistribution::add(const Configuration& c) {
  if (!(bin > 0 && std::isfinite(bin))) throw ParameterError("rdf-bin", bin, "(0, inf)");
  if (!(r_max > bin && 2.0 * r_max <= std::min(c.Lx, c.Ly)))
    throw ParameterError("rdf-max", r_max, "(rdf-bin, min(Lx, Ly)/2 = " + std::to_string(0.5 * std::min(c.Lx, c.Ly)) + "]");
  const std::size_t bins = static_cast<std::size_t>(r_max / bin);
  for (auto& v : counts)
    if (v.size() != bins) v.assign(bins, 0.0);
  const Grid grid(c, r_max);
  grid.for_pairs(c, r_max, [&](std::int32_t i, std::int32_t j, double, double, double r2) {
    const std::size_t k = static_cast<std::size_t>(std::sqrt(r2) / bin);
    if (k < bins) counts[pair_index(c.species[i], c.species[j])][k] += 1.0;
  });
  frames += 1.0;
}

std::array<std::vector<double>, 3> PairDistribution::g(const Configuration& ref) const {
  std::array<std::vector<double>, 3> out;
  const double area = ref.Lx * ref.Ly;
  const std::array<double, 3> pairs = unordered_pairs(ref);  // each counted once, as add() counts them
  for (int p = 0; p < 3; ++p)
    for (std::size_t k = 0; k < counts[p].size(); ++k) {
      const double r0 = k * bin, r1 = (k + 1) * bin;
      const double ideal = frames * pairs[p] / area * std::numbers::pi * (r1 * r1 - r0 * r0);
      out[p].push_back(ideal > 0 ? counts[p][k] / ideal : 0.0);
    }
  return out;
}

SnapshotSums::Snapshot SnapshotSums::add(const Configuration& c, const ModelParameters& m, double order_cutoff) {
  double ke[2] = {0, 0}, count[2] = {0, 0};
  for (size_t i = 0; i < c.size(); ++i) {
    const int s = c.species[i];
    const double mass = m.mass(s);
    ke[s] += 0.5 * mass * (c.vx[i] * c.vx[i] + c.vy[i] * c.vy[i]);
    count[s] += 1;
    for (double v : {c.vx[i], c.vy[i]}) {
      // Moments of the velocity component in thermal units of the species.
      const double u2 = mass * v * v;
      v2[s] += u2;
      v4[s] += u2 * u2;
      vcount[s] += 1;
    }
  }
  Snapshot snap;
  snap.T_S = count[0] > 0 ? ke[0] / count[0] : 0.0;
  snap.T_L = count[1] > 0 ? ke[1] / count[1] : 0.0;
  snap.T = (ke[0] + ke[1]) / static_cast<double>(c.size());
  snap.order = bond_order(c, order_cutoff);
  samples += 1;
  sum_TS += snap.T_S, sum_TL += snap.T_L, sum_T += snap.T;
  sum_q4 += snap.order.q4, sum_q6 += snap.order.q6, sum_F += snap.order.F_S1;
  sum_psi6 += hexatic_order(c, m);
  histogram.add(c, m);
  return snap;
}

double SnapshotSums::excess_kurtosis(int s) const {
  const double m2 = v2[s] / std::max(1.0, vcount[s]), m4 = v4[s] / std::max(1.0, vcount[s]);
  return m2 > 0 ? m4 / (m2 * m2) - 3.0 : 0.0;
}

std::array<Estimate, 3> pooled_contact_values(const std::vector<const ContactHistogram*>& blocks,
                                              const std::vector<double>& samples, const Configuration& c,
                                              const ModelParameters& m, double relative_width, int bins) {
  ContactHistogram pooled;
  pooled.relative_width = relative_width;
  pooled.bins = bins;
  pooled.clear();
  double pooled_samples = 0;
  for (size_t k = 0; k < blocks.size(); ++k) {
    pooled.add(*blocks[k]);
    pooled_samples += samples[k];
  }
  const auto chi_all = pooled.contact_values(c, m, pooled_samples);
  std::vector<std::array<double, 3>> leave_one_out;
  for (size_t b = 0; b < blocks.size(); ++b) {
    if (samples[b] <= 0) continue;
    ContactHistogram rest = pooled;
    for (int p = 0; p < 3; ++p)
      for (size_t k = 0; k < rest.counts[p].size() && k < blocks[b]->counts[p].size(); ++k)
        rest.counts[p][k] -= blocks[b]->counts[p][k];
    leave_one_out.push_back(rest.contact_values(c, m, pooled_samples - samples[b]));
  }
  std::array<Estimate, 3> out;
  const double B = static_cast<double>(leave_one_out.size());
  for (int p = 0; p < 3; ++p) {
    double jk_mean = 0;
    for (const auto& v : leave_one_out) jk_mean += v[p];
    double var = 0;
    if (B > 1) {
      jk_mean /= B;
      for (const auto& v : leave_one_out) var += std::pow(v[p] - jk_mean, 2);
      var *= (B - 1) / B;  // jackknife variance
    }
    out[p] = {chi_all[p], std::sqrt(var)};
  }
  return out;
}

}  // namespace granmix::sim
