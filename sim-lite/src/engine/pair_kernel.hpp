#pragma once
// The one pair test of the engine (docs/sampler.md §2, Eq. S2): when does a pair at
// relative position r = (dx, dy) and velocity g = (dvx, dvy) first reach contact
// distance sigma? Every scan of a neighbour list (branching, compacting, growing
// disks) calls these functions, so the scans agree bit for bit by construction.
#include <cmath>

namespace granmix::sim::engine {

// Fixed diameters: |r + g t| = sigma solves t^2 g^2 + 2 t b + c = 0 with
// b = r.g and c = r^2 - sigma^2.
struct FixedPair {
  double c;     // r^2 - sigma^2 (< 0: a round-off overlap)
  double b;     // r.g (< 0: approaching)
  double disc;  // b^2 - g^2 c
};

// `sigma2` = sigma * sigma, formed once per scan (Engine::contact_squares): the same number.
inline FixedPair fixed_pair(double dx, double dy, double dvx, double dvy, double sigma2) {
  const double c = dx * dx + dy * dy - sigma2;
  const double b = dx * dvx + dy * dvy;
  const double v2 = dvx * dvx + dvy * dvy;
  return {c, b, b * b - v2 * c};
}

// Whether the pair can collide before `best`, in one branch, not three: whether a
// candidate approaches is a coin flip the predictor cannot learn. A hit approaches
// (b < 0), has a real root (disc > 0) and has t >= c / (-2b) below best. With c <= 0
// (a round-off overlap while approaching) the last two hold and the time is 0.
// Written b (-2 best), not (-2 b) best: scaling by -2 is exact, so both are the same
// number (below |best| = DBL_MAX / 2), and a scan's -2 best0 is one product per list.
inline bool before_bound(const FixedPair& p, double best) { return p.c < p.b * (-2.0 * best); }
inline bool may_collide_before(const FixedPair& p, double best) {
  return (p.b < 0.0) & (p.disc > 0.0) & before_bound(p, best);
}

// The contact time of a pair for which may_collide_before() holds: the smaller root,
// written without cancellation.
inline double fixed_contact_time(const FixedPair& p) { return p.c <= 0.0 ? 0.0 : p.c / (std::sqrt(p.disc) - p.b); }

// Growing disks (Lubachevsky-Stillinger): the contact distance is sigma0 s(t), s(t) =
// s_now + rate t. Returns false when the pair never reaches contact, else the time in t.
inline bool growing_contact_time(double dx, double dy, double dvx, double dvy, double sigma0, double s_now, double rate,
                                 double& t) {
  const double sig = sigma0 * s_now;
  const double c = dx * dx + dy * dy - sig * sig;
  const double grow = sigma0 * rate;  // d(sigma s)/dt
  const double B = dx * dvx + dy * dvy - sig * grow;
  const double A = dvx * dvx + dvy * dvy - grow * grow;
  if (c <= 0.0) {
    if (B >= 0.0) return false;
    t = 0.0;
    return true;
  }
  if (B >= 0.0 && A >= 0.0) return false;
  const double disc = B * B - A * c;
  if (disc < 0.0) return false;
  t = c / (-B + std::sqrt(disc));
  return true;
}

}  // namespace granmix::sim::engine
