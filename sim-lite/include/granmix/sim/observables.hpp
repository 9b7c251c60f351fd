#pragma once
// Snapshot observables (docs/sampler.md §6): bond-orientational order of the
// large disks, contact histograms for g_ij(r) near contact, x-profiles.
#include <array>
#include <vector>

#include "granmix/core/statistics.hpp"
#include "granmix/sim/model.hpp"

namespace granmix::sim {

// q_k of the seed (Eq. q46): large particles only, neighbours = large particles
// closer than `cutoff` (record it: a cutoff between a and sqrt(2) a of the S1
// lattice gives q4 = 1, q6 = 0 in a perfect crystal).
struct BondOrder {
  double q4 = 0, q6 = 0;
  double F_S1 = 0;  // fraction of L with q4^m > 0.8 having >= 3 such neighbours
  std::vector<double> q4_local;  // per particle (S: 0)
};
BondOrder bond_order(const Configuration& c, double cutoff, double q4_threshold = 0.8);

// Global hexatic order |<psi6_k>| over all particles (docs/sampler.md §6):
// psi6_k = mean of exp(6 i theta_kj) over the neighbours j with r_kj < relative_cutoff
// sigma_kj (any species). About 1/sqrt(N) in an isotropic fluid, O(1) in a
// hexatic or hexagonal-crystal state: the reference table uses it to say where
// a mixture stops being a homogeneous fluid.
double hexatic_order(const Configuration& c, const ModelParameters& model, double relative_cutoff = 1.4);

// Pair counts in shells [sigma_ij (1 + k w), sigma_ij (1 + (k+1) w)), k < bins.
struct ContactHistogram {
  double relative_width = 0.005;
  int bins = 10;
  std::array<std::vector<double>, 3> counts;  // per pair SS, LS, LL
  void add(const Configuration& c, const ModelParameters& model);
  void add(const ContactHistogram& other);  // same binning
  void clear();
  // g_ij at contact by a quadratic least-squares fit over the bins, extrapolated
  // to r = sigma_ij (Eq. S5); `snapshots` snapshots of configuration-like counts.
  std::array<double, 3> contact_values(const Configuration& reference, const ModelParameters& model,
                                       double snapshots) const;
};

// Contact values pooled over blocks of histograms, with jackknife errors over the blocks
// (the extrapolation is nonlinear, so blocks are not averaged one by one). `samples[k]`
// snapshots went into block k.
std::array<Estimate, 3> pooled_contact_values(const std::vector<const ContactHistogram*>& blocks,
                                              const std::vector<double>& samples, const Configuration& reference,
                                              const ModelParameters& model, double relative_width, int bins);

// Eq. (S4): chi_ab from `collisions` a-b collisions in `duration` (per-particle frequency
// omega_ab = C (1 + delta_ab) / (N_a t) = 2 n_b' sigma_ab chi_ab sqrt(pi/2) s_ab, at temperatures
// T = {T_S, T_L}); 0 when a species is absent or a temperature is not positive.
double collision_route_chi(double collisions, double duration, int a, int b, const double (&N)[2], double area,
                           const double (&T)[2], const ModelParameters& model);

// The collision route from frames (docs/sampler.md Eq. S6): pairs whose free flight from a frame
// (positions and velocities) brings them to contact within k tau, k = 1..kHorizons, counted per
// pair type. As tau -> 0 the count per unit time is the flux of approaching pairs through contact,
// which is the collision frequency itself (pre-collisional correlations included); the O(tau)
// bias from the pair density's slope near contact is removed by extrapolating the kHorizons
// rates linearly to tau = 0. Needs velocities at the frame times (zero velocities: no count).
struct ApproachCounts {
  static constexpr int kHorizons = 4;
  double tau = 0;  // > 0 before the first add (approach_horizon picks one)
  double frames = 0;
  std::array<std::array<double, kHorizons>, 3> counts{};  // pair type x horizon bin ((k-1) tau, k tau]
  double overlapping = 0;  // pairs closer than sigma_ij in the frames (soft contacts, float32 round-off): skipped
  void add(const Configuration& c, const ModelParameters& model);
  // chi_ij (Eq. S4 inverted) extrapolated to tau = 0, at the mean temperatures T_S, T_L of the
  // frames counted; NaN for a pair without particles or without counts.
  std::array<double, 3> chi(const Configuration& reference, const ModelParameters& model, double T_S, double T_L) const;
};
// A horizon tau for ApproachCounts such that about `per_particle` approaches per particle fall
// within tau in frame c (0 when the frame has no approaching pairs, e.g. zero velocities).
double approach_horizon(const Configuration& c, const ModelParameters& model, double per_particle = 0.05);

// The snapshot observables summed over a block of snapshots (docs/sampler.md §6): the one
// measurement the sampler and trajectory analysis (workflows/analyze.hpp) both make.
struct SnapshotSums {
  double samples = 0;
  double sum_TS = 0, sum_TL = 0, sum_T = 0, sum_q4 = 0, sum_q6 = 0, sum_F = 0, sum_psi6 = 0;
  double v2[2] = {0, 0}, v4[2] = {0, 0}, vcount[2] = {0, 0};  // velocity-component moments
  ContactHistogram histogram;  // set its relative_width and bins before the first add
  struct Snapshot {
    double T_S = 0, T_L = 0, T = 0;
    BondOrder order;
  };
  // Adds one snapshot; q4, q6 from large disks closer than `order_cutoff`.
  Snapshot add(const Configuration& c, const ModelParameters& model, double order_cutoff);
  // <v^4>/<v^2>^2 - 3 of one velocity component of `species` (0 for a Gaussian).
  double excess_kurtosis(int species) const;
};

// Profiles along x at the bin centres x: phi (centre-based), x_S, q4 of the large disks, T_S, T_L.
struct Profiles {
  std::vector<double> x, phi, x_S, q4, T_S, T_L;
};

struct ProfileAccumulator {
  double bin_width = 2.2;  // requested; the actual width divides Lx
  int bins = 0;
  double width = 0;
  std::vector<double> covered, count_S, count_L, q4_sum, kinetic_S, kinetic_L;
  double snapshots = 0;
  // `shift` is added to every x (mod Lx) before binning (interface tracking).
  void add(const Configuration& c, const ModelParameters& model, const BondOrder& order, double shift = 0.0);
  Profiles result(double Ly) const;  // the averages over the snapshots added (box height Ly)
};

// Partial pair distribution functions g_ij(r) in shells [k dr, (k+1) dr) up to r_max (docs/sampler.md
// §9): ordered pairs (i of species a, j of b) counted per frame, normalised by N_a n_b' times the
// shell area (n_b' = (N_b - delta_ab)/A), so g -> 1 in an ideal gas and at large r.
struct PairDistribution {
  double bin = 0.02;   // dr, in the units of the positions (sigma_L)
  double r_max = 5.0;  // below half the shorter box side
  std::array<std::vector<double>, 3> counts;  // per pair SS, LS, LL
  double frames = 0;
  void add(const Configuration& c);
  // g_ij at the shell centres (r_k = (k + 1/2) dr), for the reference frame's N_a, N_b, box.
  std::array<std::vector<double>, 3> g(const Configuration& reference) const;
};

// The shift that puts the centre of mass (in x, on the periodic circle) of the
// crystalline large disks (q4^m > threshold) at Lx/2; 0 if there are none. Aligning
// snapshots with it keeps a drifting slab from smearing the averaged profiles.
double slab_centring_shift(const Configuration& c, const BondOrder& order, double threshold = 0.8);

}  // namespace granmix::sim
