// First Sonine correction: docs/kinetic-theory.md §8 (Eqs. 31-37).
#include "granmix/theory/sonine.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_roots.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

#include "bracketed_root.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/theory/transient.hpp"

namespace granmix::theory {
namespace {

constexpr int kNodes = 6;  // Gauss rules exact to degree 11; the integrands have degree <= 8 (Eq. 33)
constexpr int kLambdaNodes = 7;  // Chebyshev interpolation exact to degree 6, the moments' degree in lambda

struct Rule {
  std::vector<double> x, w;
};

// GSL's fixed-order rules: Hermite with weight exp(-x^2/2) (normalised to a standard
// normal) and generalised Laguerre with weight u^alpha exp(-u).
Rule fixed_rule(const gsl_integration_fixed_type* type, double b, double alpha, double normalisation) {
  gsl_integration_fixed_workspace* w = gsl_integration_fixed_alloc(type, kNodes, 0.0, b, alpha, 0.0);
  Rule r;
  const double* x = gsl_integration_fixed_nodes(w);
  const double* wt = gsl_integration_fixed_weights(w);
  for (int k = 0; k < kNodes; ++k) {
    r.x.push_back(x[k]);
    r.w.push_back(wt[k] / normalisation);
  }
  gsl_integration_fixed_free(w);
  return r;
}

struct Rules {
  Rule normal, laguerre0, laguerre_half;
  Rules()
      : normal(fixed_rule(gsl_integration_fixed_hermite, 0.5, 0.0, std::sqrt(2.0 * std::numbers::pi))),
        laguerre0(fixed_rule(gsl_integration_fixed_laguerre, 1.0, 0.0, 1.0)),
        laguerre_half(fixed_rule(gsl_integration_fixed_laguerre, 1.0, 0.5, 1.0)) {}
};
const Rules& rules() {
  static const Rules r;
  return r;
}

inline double sonine2(double x) { return 0.5 * x * x - 2.0 * x + 1.0; }  // S_2 in 2D, Eq. (31)

// The integrand of Eq. (32) in scaled variables at one point: x = g / s, w = W / (s sqrt(lambda (1 - lambda))),
// impact normal e_x, approaching (x1 < 0). Accumulates weight * {1, S_i, S_j} x {1, d2, d4}.
void accumulate(double A, double B, double lambda, double x1, double x2, double w1, double w2, double weight,
                double out[9]) {
  const double mu = 1.0 - lambda, r = std::sqrt(lambda * mu);
  const double vx = lambda * x1 + r * w1, vy = lambda * x2 + r * w2;  // v_i / s
  const double x2n = x1 * x1 + x2 * x2, w2n = w1 * w1 + w2 * w2, xw = x1 * w1 + x2 * w2;
  const double ci2 = 0.5 * (lambda * x2n + 2.0 * r * xw + mu * w2n);  // m_i v_i^2 / (2 T_i)
  const double cj2 = 0.5 * (mu * x2n - 2.0 * r * xw + lambda * w2n);
  const double v2 = vx * vx + vy * vy;
  const double px = vx - (A * x1 - B);  // v_i' / s, Eq. (3) with g.n = s x1, n = e_x; B: the Delta model (Eq. 42)
  const double p2 = px * px + vy * vy;
  const double d2 = p2 - v2, d4 = p2 * p2 - v2 * v2;
  const double si = sonine2(ci2), sj = sonine2(cj2);
  const double f[3] = {1.0, d2, d4};
  for (int k = 0; k < 3; ++k) {
    out[3 * k + 0] += weight * f[k];
    out[3 * k + 1] += weight * f[k] * si;
    out[3 * k + 2] += weight * f[k] * sj;
  }
}

}  // namespace

PairMoments pair_moments_by_quadrature(double A, double lambda, double B) {
  if (!(lambda > 0.0 && lambda < 1.0)) throw ParameterError("lambda", lambda, "(0, 1)");
  const Rules& R = rules();
  double sum[9] = {};
  // E[|x1| Theta(-x1) h(x1)] over a standard normal x1 = -t: (1/sqrt(2 pi)) int_0^inf t e^{-t^2/2} H(t) dt,
  // H(t) = h(-t). With u = t^2/2 the even part of H is a polynomial in u (Laguerre, alpha = 0) and
  // the odd part t times one (Laguerre, alpha = 1/2, factor sqrt 2): exact for polynomial h.
  const double c = 1.0 / std::sqrt(2.0 * std::numbers::pi);
  for (int part = 0; part < 2; ++part) {
    const Rule& L = part == 0 ? R.laguerre0 : R.laguerre_half;
    for (std::size_t k = 0; k < L.x.size(); ++k) {
      const double t = std::sqrt(2.0 * L.x[k]);
      // even: (H(t) + H(-t)) / 2; odd: sqrt 2 (H(t) - H(-t)) / (2 t)
      const double wt_plus = part == 0 ? 0.5 * L.w[k] : std::numbers::sqrt2 * L.w[k] / (2.0 * t);
      const double wt_minus = part == 0 ? 0.5 * L.w[k] : -wt_plus;
      for (std::size_t a = 0; a < R.normal.x.size(); ++a)
        for (std::size_t b = 0; b < R.normal.x.size(); ++b)
          for (std::size_t d = 0; d < R.normal.x.size(); ++d) {
            const double w3 = c * R.normal.w[a] * R.normal.w[b] * R.normal.w[d];
            accumulate(A, B, lambda, -t, R.normal.x[a], R.normal.x[b], R.normal.x[d], w3 * wt_plus, sum);
            accumulate(A, B, lambda, t, R.normal.x[a], R.normal.x[b], R.normal.x[d], w3 * wt_minus, sum);
          }
    }
  }
  // The impact direction: the integrand is invariant under a common rotation, so the
  // integral over the normal's angle is 2 pi times the value at n = e_x (Eq. 32).
  const double two_pi = 2.0 * std::numbers::pi;
  PairMoments m;
  PairMomentCoefficients* parts[3] = {&m.frequency, &m.second, &m.fourth};
  for (int k = 0; k < 3; ++k) *parts[k] = {two_pi * sum[3 * k + 1], two_pi * sum[3 * k + 2], two_pi * sum[3 * k]};
  return m;
}

namespace {

constexpr int kANodes = 5;  // Chebyshev interpolation in A exact to degree 4, the moments' degree in A

using PairPolynomials = std::array<std::array<double, kLambdaNodes>, 6>;

// The moments are polynomials of degree <= 6 in lambda, <= 4 in A = mu_ji (1 + alpha_ij), in (0, 2],
// and <= 4 in the Delta model's B = 2 mu_ji Delta / s (Eqs. 33, 42), with universal coefficients:
// one table of Chebyshev coefficients in (t = 2 lambda - 1, u = A - 1) for each power of B, for all
// mixtures, built once per process by quadrature at the nodes (the B powers only when first needed).
constexpr int kBPowers = 5;
struct UniversalTable {
  // c[q][k][l]: part q (second c0, ci, cj; fourth c0, ci, cj), t^k, T_l(u), at one power of B.
  using Slice = std::array<std::array<std::array<double, kANodes>, kLambdaNodes>, 6>;
  std::array<Slice, kBPowers> c{};
  explicit UniversalTable(int powers) {
    // Values at B = 0, 1/4, ..., 1; monomial coefficients in B by the exact Vandermonde inverse.
    std::array<Slice, kBPowers> values{};
    auto node = [](int k, int n) { return std::cos(std::numbers::pi * (k + 0.5) / n); };
    for (int b = 0; b < powers; ++b)
      for (int k = 0; k < kLambdaNodes; ++k)
        for (int l = 0; l < kANodes; ++l) {
          const double B = powers == 1 ? 0.0 : 0.25 * b;
          const PairMoments m = pair_moments_by_quadrature(node(l, kANodes) + 1.0, 0.5 * (node(k, kLambdaNodes) + 1.0), B);
          const PairMomentCoefficients* parts[2] = {&m.second, &m.fourth};
          for (int p = 0; p < 2; ++p) {
            values[b][3 * p + 0][k][l] = parts[p]->maxwellian;
            values[b][3 * p + 1][k][l] = parts[p]->own;
            values[b][3 * p + 2][k][l] = parts[p]->partner;
          }
        }
    std::array<Slice, kBPowers> monomial{};
    if (powers == 1) {
      monomial[0] = values[0];
    } else {
      // Lagrange basis on the nodes B_b = b/4 expanded into powers of B.
      double basis[kBPowers][kBPowers] = {};  // basis[b][p]: coefficient of B^p in L_b(B)
      for (int b = 0; b < kBPowers; ++b) {
        double poly[kBPowers] = {1.0, 0, 0, 0, 0};
        double denom = 1.0;
        int degree = 0;
        for (int o = 0; o < kBPowers; ++o) {
          if (o == b) continue;
          const double root = 0.25 * o;
          for (int p = degree + 1; p >= 1; --p) poly[p] = poly[p - 1] - root * poly[p];
          poly[0] *= -root;
          ++degree;
          denom *= 0.25 * (b - o);
        }
        for (int p = 0; p < kBPowers; ++p) basis[b][p] = poly[p] / denom;
      }
      for (int p = 0; p < kBPowers; ++p)
        for (int q = 0; q < 6; ++q)
          for (int k = 0; k < kLambdaNodes; ++k)
            for (int l = 0; l < kANodes; ++l) {
              double sum = 0.0;
              for (int b = 0; b < kBPowers; ++b) sum += basis[b][p] * values[b][q][k][l];
              monomial[p][q][k][l] = sum;
            }
    }
    // Two-dimensional discrete Chebyshev transform of each power's slice.
    for (int p = 0; p < powers; ++p)
      for (int q = 0; q < 6; ++q)
        for (int m = 0; m < kLambdaNodes; ++m)
          for (int n = 0; n < kANodes; ++n) {
            double sum = 0.0;
            for (int k = 0; k < kLambdaNodes; ++k)
              for (int l = 0; l < kANodes; ++l)
                sum += monomial[p][q][k][l] * std::cos(std::numbers::pi * m * (k + 0.5) / kLambdaNodes) *
                       std::cos(std::numbers::pi * n * (l + 0.5) / kANodes);
            c[p][q][m][n] = (m == 0 ? 1.0 : 2.0) * (n == 0 ? 1.0 : 2.0) * sum / (kLambdaNodes * kANodes);
          }
    // The t direction from Chebyshev series to powers of t (t in [-1, 1], degree 6: well
    // conditioned), once here, so that a pair's polynomials for a new A are one contraction over u
    // and a residual evaluates every polynomial with one set of powers of t.
    double T[kLambdaNodes][kLambdaNodes] = {};  // T[m][k]: coefficient of t^k in T_m(t)
    T[0][0] = 1.0;
    T[1][1] = 1.0;
    for (int m = 2; m < kLambdaNodes; ++m)
      for (int k = 0; k < kLambdaNodes; ++k) T[m][k] = (k > 0 ? 2.0 * T[m - 1][k - 1] : 0.0) - T[m - 2][k];
    for (int p = 0; p < powers; ++p)
      for (int q = 0; q < 6; ++q) {
        const auto chebyshev = c[p][q];
        for (int k = 0; k < kLambdaNodes; ++k)
          for (int n = 0; n < kANodes; ++n) {
            double sum = 0.0;
            for (int m = 0; m < kLambdaNodes; ++m) sum += chebyshev[m][n] * T[m][k];
            c[p][q][k][n] = sum;
          }
      }
  }
};

const UniversalTable& universal_table(bool with_delta) {
  static const UniversalTable plain(1);
  if (!with_delta) return plain;
  static const UniversalTable delta(kBPowers);
  return delta;
}

// Coefficients of t^k, t = 2 lambda - 1, of the six linear parts for one A, per power of B.
std::array<PairPolynomials, kBPowers> pair_polynomials(double A, bool with_delta) {
  const UniversalTable& U = universal_table(with_delta);
  const double u = A - 1.0;
  double Tl[kANodes];
  Tl[0] = 1.0, Tl[1] = u;
  for (int l = 2; l < kANodes; ++l) Tl[l] = 2.0 * u * Tl[l - 1] - Tl[l - 2];
  std::array<PairPolynomials, kBPowers> poly{};
  for (int p = 0; p < (with_delta ? kBPowers : 1); ++p)
    for (int q = 0; q < 6; ++q)
      for (int m = 0; m < kLambdaNodes; ++m) {
        double sum = 0.0;
        for (int l = 0; l < kANodes; ++l) sum += U.c[p][q][m][l] * Tl[l];
        poly[p][q][m] = sum;
      }
  return poly;
}


}  // namespace

namespace {
using PairTable = std::array<PairPolynomials, kBPowers>;

// The last few balances' pair tables by (A of SS, SL, LS, LL; Delta model or not), per thread: a
// T(phi) curve, a fit or a scan reuses the same A's at every point, so a balance costs a lookup and
// one reference count (one shared_ptr for the four pairs: the atomic counts were a tenth of a solve).
struct BalanceTables {
  std::array<PairTable, 4> pair;  // index 2 i + j
};
const std::shared_ptr<const BalanceTables>& cached_balance_tables(const std::array<double, 4>& A, bool with_delta) {
  struct Entry {
    std::array<double, 4> A{};
    bool with_delta = false;
    std::shared_ptr<const BalanceTables> tables;
  };
  thread_local std::array<Entry, 8> cache{};
  thread_local unsigned next = 0;
  for (const Entry& e : cache)
    if (e.tables && e.A == A && e.with_delta == with_delta) return e.tables;
  auto built = std::make_shared<BalanceTables>();
  for (int k = 0; k < 4; ++k) {
    int same = -1;  // self pairs usually share A = (1 + alpha)/2
    for (int l = 0; l < k; ++l)
      if (A[l] == A[k]) same = l;
    built->pair[k] = same >= 0 ? built->pair[same] : pair_polynomials(A[k], with_delta);
  }
  Entry& e = cache[next++ % cache.size()];
  e = {A, with_delta, std::move(built)};
  return e.tables;
}

inline double dot_powers(const std::array<double, kLambdaNodes>& c, const double (&tp)[kLambdaNodes]) {
  double sum = 0.0;
  for (int k = 0; k < kLambdaNodes; ++k) sum += c[k] * tp[k];
  return sum;
}
}  // namespace

SonineBalance::SonineBalance(const EnergyBalance& maxwellian) : maxwellian_(maxwellian) {
  const Mixture& m = maxwellian_.mixture();
  const double delta = maxwellian_.driving().delta;
  for (int i = 0; i < kSpecies; ++i) inverse_mass_[i] = 1.0 / m.mass(i);
  std::array<double, 4> A{};
  for (int i = 0; i < kSpecies; ++i)
    for (int j = 0; j < kSpecies; ++j) {
      const double mu_ji = m.mass(j) / (m.mass(i) + m.mass(j));
      A[2 * i + j] = mu_ji * (1.0 + maxwellian_.restitution()(i, j));
      Pair& p = pair_[i][j];
      p.prefactor = maxwellian_.number_density(j) * m.contact_distance(i, j) * maxwellian_.contact_values()(i, j);
      p.delta_scale = 2.0 * mu_ji * delta;
      p.self = i == j;
      p.with_delta = delta > 0.0;
    }
  const std::shared_ptr<const BalanceTables>& tables = cached_balance_tables(A, delta > 0.0);
  tables_ = tables;
  for (int i = 0; i < kSpecies; ++i)
    for (int j = 0; j < kSpecies; ++j) {
      Pair& p = pair_[i][j];
      p.table = &tables->pair[2 * i + j];
      for (int k = 0; k < 6; ++k) p.at_half[k] = (*p.table)[0][k][0];  // t = 0
    }
  if (delta == 0.0) {
    for (int r = 0; r < 2; ++r) {
      const Pair& p = pair_[r][1 - r];
      for (int q = 0; q < 6; ++q)
        for (int k = 0; k < kLambdaNodes; ++k)
          fast_.cross[r][q][k] = p.prefactor * (*p.table)[0][q][k] * (r == 1 && k % 2 == 1 ? -1.0 : 1.0);
    }
    for (int i = 0; i < kSpecies; ++i) {
      for (int q = 0; q < 6; ++q) fast_.self[i][q] = pair_[i][i].prefactor * pair_[i][i].at_half[q];
      fast_.half_mass[i] = 0.5 * m.mass(i);
    }
    const Driving& d = maxwellian_.driving();
    fast_.friction = d.model == DrivingModel::langevin ? 32.0 * d.gamma : 0.0;
  }
}

// Eq. (35) on the hot path: the same sums as evaluate() + solve_cumulants() with the prefactors
// folded in, one square root and one division for both cross pairs (s_SL = s_LS, t_LS = -t_SL).
SonineCoefficients SonineBalance::fast_residual(const Temperatures& T, Temperatures& F) const {
  const FastPath& f = fast_;
  const double theta[2] = {T[0] * inverse_mass_[0], T[1] * inverse_mass_[1]};
  const double s2 = theta[0] + theta[1];
  const double t = (theta[0] - theta[1]) / s2;
  // The residual is latency-bound: powers and sums as shallow trees (depth 3), not Horner chains.
  static_assert(kLambdaNodes == 7);
  const double t2 = t * t, t3 = t2 * t, t4 = t2 * t2, t5 = t4 * t, t6 = t4 * t2;
  double R[2][6];
  for (int r = 0; r < 2; ++r)
    for (int q = 0; q < 6; ++q) {
      const double* c = f.cross[r][q];
      R[r][q] = ((c[0] + c[1] * t) + (c[2] * t2 + c[3] * t3)) + ((c[4] * t4 + c[5] * t5) + c[6] * t6);
    }
  const double s = std::sqrt(s2);
  const double c2x = s * s2, c4x = c2x * s2;  // s^3, s^5 of the cross pairs
  double M[2][2], b[2], c2self[2];
  for (int i = 0; i < 2; ++i) {
    const int j = 1 - i;
    const double ss2 = 2.0 * theta[i];
    const double c2 = std::sqrt(ss2) * ss2, c4 = c2 * ss2;
    c2self[i] = c2;
    const double* K = f.self[i];
    const double* X = R[i];
    const double e = 8.0 * theta[i];
    b[i] = c4 * K[3] - e * c2 * K[0] + c4x * X[3] - e * c2x * X[0];
    M[i][i] = c4 * (K[4] + K[5]) - e * c2 * (K[1] + K[2]) + c4x * X[4] - e * c2x * X[1] - f.friction * theta[i] * theta[i];
    M[i][j] = c4x * X[5] - e * c2x * X[2];
  }
  const double det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
  const double scale = std::abs(M[0][0] * M[1][1]) + std::abs(M[0][1] * M[1][0]);
  if (!(std::abs(det) > 1e-14 * scale) || !std::isfinite(det))
    throw NoSolution("Sonine: the fourth-moment balances are singular (a species without collisions or bath)");
  const double inv_det = 1.0 / det;
  const SonineCoefficients a = {(-b[0] * M[1][1] + b[1] * M[0][1]) * inv_det, (-b[1] * M[0][0] + b[0] * M[1][0]) * inv_det};
  for (int i = 0; i < 2; ++i) {
    const int j = 1 - i;
    const double* K = f.self[i];
    const double* X = R[i];
    const double gain = c2self[i] * (K[0] + a[i] * (K[1] + K[2])) + c2x * (X[0] + a[i] * X[1] + a[j] * X[2]);
    F[i] = maxwellian_.bath_input_rate(i, T) + f.half_mass[i] * gain;  // -Gamma_ij summed over j
  }
  return a;
}

SonineBalance::Evaluated SonineBalance::evaluate(int i, int j, const Temperatures& T) const {
  const double ti = T[i] * inverse_mass_[i], tj = T[j] * inverse_mass_[j];
  const double s2 = ti + tj;
  Evaluated e;
  e.s = std::sqrt(s2);
  const Pair& p = pair_[i][j];
  double tp[kLambdaNodes] = {1.0, 0, 0, 0, 0, 0, 0};
  if (p.self) {
    for (int k = 0; k < 3; ++k) e.second[k] = p.at_half[k], e.fourth[k] = p.at_half[3 + k];
  } else {
    const double t = (ti - tj) / s2;  // 2 lambda - 1
    for (int k = 1; k < kLambdaNodes; ++k) tp[k] = tp[k - 1] * t;
    for (int k = 0; k < 3; ++k) e.second[k] = dot_powers((*p.table)[0][k], tp), e.fourth[k] = dot_powers((*p.table)[0][3 + k], tp);
  }
  if (p.with_delta) {
    // Delta model (Eq. 42): polynomials of degree 4 in B = 2 mu_ji Delta / s.
    const double B = p.delta_scale / e.s;
    double Bp = 1.0;
    for (int power = 1; power < kBPowers; ++power) {
      Bp *= B;
      const auto& c = (*p.table)[power];
      for (int k = 0; k < 3; ++k) {
        e.second[k] += Bp * (p.self ? c[k][0] : dot_powers(c[k], tp));
        e.fourth[k] += Bp * (p.self ? c[3 + k][0] : dot_powers(c[3 + k], tp));
      }
    }
  }
  return e;
}

namespace {
// Coefficients of a_i and a_j: for a self pair both distributions carry the same a_i.
inline double linear(const double c[3], int i, int j, const SonineCoefficients& a) {
  return c[0] + a[i] * c[1] + a[j] * c[2];
}
}  // namespace

double SonineBalance::collision_frequency(int i, int j, const Temperatures& T, const SonineCoefficients& a) const {
  const Mixture& m = maxwellian_.mixture();
  const double ti = T[i] / m.mass(i), tj = T[j] / m.mass(j);
  const double lambda = ti / (ti + tj);
  // The frequency is not on the hot path: evaluated by quadrature (lambda = 1/2 for a self pair).
  const double mu_ji = m.mass(j) / (m.mass(i) + m.mass(j));
  const PairMoments pm = pair_moments_by_quadrature(mu_ji * (1.0 + maxwellian_.restitution()(i, j)), lambda);
  const double c[3] = {pm.frequency.maxwellian, pm.frequency.own, pm.frequency.partner};
  return pair_[i][j].prefactor * std::sqrt(ti + tj) * linear(c, i, j, a);
}

double SonineBalance::collisional_loss_rate(int i, int j, const Temperatures& T, const SonineCoefficients& a) const {
  const Evaluated e = evaluate(i, j, T);
  const double rate_v2 = pair_[i][j].prefactor * e.s * e.s * e.s * linear(e.second, i, j, a);
  return -0.5 * maxwellian_.mixture().mass(i) * rate_v2;
}

double SonineBalance::fourth_moment_rate(int i, int j, const Temperatures& T, const SonineCoefficients& a) const {
  const Evaluated e = evaluate(i, j, T);
  const double s2 = e.s * e.s;
  return pair_[i][j].prefactor * e.s * s2 * s2 * linear(e.fourth, i, j, a);
}

Temperatures SonineBalance::time_derivative(const Temperatures& T, const SonineCoefficients& a) const {
  Temperatures F{};
  for (int i = 0; i < kSpecies; ++i) {
    F[i] = maxwellian_.bath_input_rate(i, T);
    for (int j = 0; j < kSpecies; ++j) F[i] -= collisional_loss_rate(i, j, T, a);
  }
  return F;
}

SonineCoefficients SonineBalance::solve_cumulants(const Evaluated (&e)[kSpecies][kSpecies], const Temperatures& T,
                                                  bool cooling_state) const {
  const Driving& d = maxwellian_.driving();
  // Row i: M[i][0] a_S + M[i][1] a_L + b_i = 0.
  double M[2][2] = {{0, 0}, {0, 0}}, b[2] = {0, 0};
  for (int i = 0; i < kSpecies; ++i) {
    const double theta = T[i] * inverse_mass_[i];
    for (int j = 0; j < kSpecies; ++j) {
      const Evaluated& p = e[i][j];
      const double s2 = p.s * p.s;
      const double c2 = pair_[i][j].prefactor * p.s * s2, c4 = c2 * s2;
      // Eq. (34)/(36): sum_j R4_ij - 8 theta_i sum_j R2_ij (the bath's and the cooling's shared part)
      double own = c4 * p.fourth[1] - 8.0 * theta * c2 * p.second[1];
      const double partner = c4 * p.fourth[2] - 8.0 * theta * c2 * p.second[2];
      b[i] += c4 * p.fourth[0] - 8.0 * theta * c2 * p.second[0];
      if (cooling_state) own -= 8.0 * theta * c2 * p.second[0];  // the a_i of <v^4> = 8 theta^2 (1 + a_i), Eq. (36)
      M[i][i] += own;
      M[i][j] += partner;
    }
    // Langevin friction: -32 gamma theta_i^2 a_i (Eq. 34); white noise adds nothing.
    if (!cooling_state && d.model == DrivingModel::langevin) M[i][i] -= 32.0 * d.gamma * theta * theta;
  }
  const double det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
  const double scale = std::abs(M[0][0] * M[1][1]) + std::abs(M[0][1] * M[1][0]);
  if (!(std::abs(det) > 1e-14 * scale) || !std::isfinite(det))
    throw NoSolution("Sonine: the fourth-moment balances are singular (a species without collisions or bath)");
  return {(-b[0] * M[1][1] + b[1] * M[0][1]) / det, (-b[1] * M[0][0] + b[0] * M[1][0]) / det};
}

SonineCoefficients SonineBalance::stationary_cumulants(const Temperatures& T, bool cooling_state) const {
  Evaluated e[kSpecies][kSpecies];
  for (int i = 0; i < kSpecies; ++i)
    for (int j = 0; j < kSpecies; ++j) e[i][j] = evaluate(i, j, T);
  return solve_cumulants(e, T, cooling_state);
}

Temperatures SonineBalance::eliminated_time_derivative(const Temperatures& T, SonineCoefficients* a_out) const {
  Temperatures F{};
  if (!pair_[0][1].with_delta) {
    const SonineCoefficients a = fast_residual(T, F);
    if (a_out) *a_out = a;
    return F;
  }
  // Delta model: the general path (powers of B = 2 mu_ji Delta / s per pair).
  Evaluated e[kSpecies][kSpecies];
  for (int i = 0; i < kSpecies; ++i)
    for (int j = 0; j < kSpecies; ++j) e[i][j] = evaluate(i, j, T);
  const SonineCoefficients a = solve_cumulants(e, T, false);
  if (a_out) *a_out = a;
  const Mixture& m = maxwellian_.mixture();
  for (int i = 0; i < kSpecies; ++i) {
    F[i] = maxwellian_.bath_input_rate(i, T);
    for (int j = 0; j < kSpecies; ++j) {
      const Evaluated& p = e[i][j];
      F[i] += 0.5 * m.mass(i) * pair_[i][j].prefactor * p.s * p.s * p.s * linear(p.second, i, j, a);  // -Gamma_ij
    }
  }
  return F;
}

std::string SonineSummary::BriefReport() const {
  std::ostringstream out;
  out.precision(10);
  out << "granmix Sonine steady state: " << report_word(termination) << ", T_S = " << T_S()
      << ", T_L = " << T_L() << ", a2_S = " << cumulants[kSmall] << ", a2_L = " << cumulants[kLarge]
      << ", iterations = " << iterations << ", residual = " << residual_norm;
  if (!message.empty()) out << " (" << message << ")";
  return out.str();
}

SonineSummary sonine_steady_state(const EnergyBalance& balance, const SolverOptions& options) {
  SonineSummary out;
  // Validates the options and throws NoSolution when no steady state exists.
  const SteadyStateSummary zeroth = steady_state_temperatures(balance, options);
  if (!zeroth.converged()) throw NoSolution("Sonine: the Maxwellian starting point did not converge: " + zeroth.BriefReport());
  out.maxwellian = zeroth.temperatures;
  const SonineBalance sonine(balance);
  const double scale = balance.input_scale();
  // Broyden's method on T from the Maxwellian solution, with the Maxwellian Jacobian (Eq. 15) as
  // the first one: the correction is O(a), so the two differ by O(a) and a few secant updates
  // converge (Eq. 35). The a_i are eliminated exactly at every T.
  Temperatures T = zeroth.temperatures, F{};
  SonineCoefficients a{};
  F = sonine.eliminated_time_derivative(T, &a);
  Temperatures F_max{};
  Jacobian2 J{};
  balance.evaluate(T, F_max, &J);
  const double inv_scale = 1.0 / scale;
  auto norm_of = [&](const Temperatures& f) { return std::max(std::abs(f[0]), std::abs(f[1])) * inv_scale; };
  double norm = norm_of(F);
  for (int it = 0; it < options.max_iterations; ++it) {
    out.iterations = it;
    if (norm <= options.residual_tolerance) {
      out.termination = Termination::converged;
      break;
    }
    const double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    if (!(std::abs(det) > 0.0) || !std::isfinite(det)) {
      out.message = "singular Jacobian";
      break;
    }
    const double inv_det = 1.0 / det;
    Temperatures step = {(-F[0] * J[1][1] + F[1] * J[0][1]) * inv_det, (-F[1] * J[0][0] + F[0] * J[1][0]) * inv_det};
    // Keep the temperatures positive: no T_i shrinks by more than 5x in one step.
    double lambda = 1.0;
    for (int i = 0; i < 2; ++i)
      if (T[i] + step[i] < 0.2 * T[i]) lambda = std::min(lambda, 0.8 * T[i] / -step[i]);
    Temperatures T_new{}, F_new{};
    SonineCoefficients a_new{};
    bool improved = false;
    double norm_new = norm;
    for (int k = 0; k < 30; ++k) {
      T_new = {T[0] + lambda * step[0], T[1] + lambda * step[1]};
      F_new = sonine.eliminated_time_derivative(T_new, &a_new);
      norm_new = norm_of(F_new);
      if (norm_new < norm) {
        improved = true;
        break;
      }
      lambda *= 0.5;
    }
    if (!improved) {
      // Round-off floor (docs Eq. 17): accept within 1e3 x the tolerance.
      out.termination = norm <= 1e3 * options.residual_tolerance ? Termination::converged : Termination::failure;
      out.message = out.converged() ? "stalled at round-off" : "line search failed";
      break;
    }
    const double dT[2] = {T_new[0] - T[0], T_new[1] - T[1]};
    // max_i |dT_i| / T_i <= tolerance, without the divisions.
    const bool small_step = std::abs(dT[0]) <= options.step_tolerance * T[0] && std::abs(dT[1]) <= options.step_tolerance * T[1];
    if (small_step || norm_new <= options.residual_tolerance) {
      T = T_new, F = F_new, a = a_new, norm = norm_new;
      out.termination = Termination::converged;
      out.iterations = it + 1;
      break;
    }
    // Good Broyden update: J += (dF - J dT) dT^T / (dT . dT).
    const double dTdT = dT[0] * dT[0] + dT[1] * dT[1];
    if (dTdT > 0.0) {
      const double inv_dTdT = 1.0 / dTdT;
      for (int i = 0; i < 2; ++i) {
        const double r = ((F_new[i] - F[i]) - (J[i][0] * dT[0] + J[i][1] * dT[1])) * inv_dTdT;
        for (int k = 0; k < 2; ++k) J[i][k] += r * dT[k];
      }
    }
    T = T_new, F = F_new, a = a_new, norm = norm_new;
  }
  out.temperatures = T;
  out.cumulants = a;
  out.residual_norm = norm;
  if (!out.converged() && out.message.empty()) {
    out.message = "maximum iterations reached";
    out.termination = Termination::no_convergence;
  }
  const Mixture& mix = balance.mixture();
  out.mean_temperature = mix.number_fraction(kSmall) * T[0] + mix.number_fraction(kLarge) * T[1];
  return out;
}

namespace {
struct CoolingData {
  const SonineBalance* balance;
};
// zeta_S - zeta_L at T = (r, 1) with the a_i of Eq. (36): the root is the cooling state (Eq. 37).
double sonine_cooling_mismatch(double log_ratio, void* raw) {
  const SonineBalance& b = *static_cast<CoolingData*>(raw)->balance;
  const Temperatures T = {std::exp(log_ratio), 1.0};
  const SonineCoefficients a = b.stationary_cumulants(T, true);
  double zeta[2];
  for (int i = 0; i < kSpecies; ++i)
    zeta[i] = (b.collisional_loss_rate(i, kSmall, T, a) + b.collisional_loss_rate(i, kLarge, T, a)) / T[i];
  return zeta[kSmall] - zeta[kLarge];
}
}  // namespace

SonineCoolingState sonine_homogeneous_cooling_state(const EnergyBalance& balance) {
  // The Maxwellian ratio brackets the search (the correction moves it by a few per cent).
  const CoolingState zeroth = homogeneous_cooling_state(balance);
  const SonineBalance sonine(balance);
  CoolingData data{&sonine};
  gsl_function F{&sonine_cooling_mismatch, &data};
  const double centre = std::log(zeroth.temperature_ratio);
  double lo = centre - 0.05, hi = centre + 0.05;
  for (int k = 0; k < 60 && sonine_cooling_mismatch(lo, &data) > 0.0; ++k) lo -= 0.1 * (k + 1);
  for (int k = 0; k < 60 && sonine_cooling_mismatch(hi, &data) < 0.0; ++k) hi += 0.1 * (k + 1);
  if (!(sonine_cooling_mismatch(lo, &data) <= 0.0 && sonine_cooling_mismatch(hi, &data) >= 0.0))
    throw NoSolution("Sonine homogeneous cooling state: cannot bracket the temperature ratio");
  const double root = detail::bracketed_root(F, lo, hi);
  SonineCoolingState s;
  s.temperature_ratio = std::exp(root);
  const Temperatures T = {s.temperature_ratio, 1.0};
  s.cumulants = sonine.stationary_cumulants(T, true);
  s.cooling_coefficient = sonine.collisional_loss_rate(kLarge, kSmall, T, s.cumulants) +
                          sonine.collisional_loss_rate(kLarge, kLarge, T, s.cumulants);
  return s;
}

}  // namespace granmix::theory
