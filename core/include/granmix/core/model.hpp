#pragma once
// The model of docs/kinetic-theory.md §1, shared by the theory and the sampler: a 2D
// binary mixture of inelastic hard disks, small (S) and large (L), driven by a bath.
// Units: sigma_L = m_L = 1 and an energy unit epsilon (temperatures are energies, k_B = 1).
// Validated here once; theory and sim-lite add only what is their own.
#include <array>
#include <cstddef>
#include <optional>
#include <string>

namespace granmix {

inline constexpr int kSmall = 0;  // species index of S
inline constexpr int kLarge = 1;  // species index of L
inline constexpr int kSpecies = 2;

// How the S-L contact distance sigma_SL follows from sigma_S, sigma_L.
enum class ContactRule {
  geometric,  // sigma_SL = sqrt(sigma_S sigma_L): spheres lying on a plane (seed paper; default)
  additive,   // sigma_SL = (sigma_S + sigma_L) / 2
  explicit_value,  // sigma_SL given by the user
};

struct Mixture {
  double size_ratio = 0.476;      // q = sigma_S / sigma_L, in (0, 1]
  double small_fraction = 0.5;    // x_S = N_S / N, in [0, 1]
  std::optional<double> mass_ratio;  // m_S / m_L; default q^2 (equal areal mass density)
  ContactRule contact_rule = ContactRule::geometric;
  double explicit_sigma_LS = 0.0;  // used only with ContactRule::explicit_value

  // Throws granmix::ParameterError naming the offending parameter.
  void validate() const;
  // Ceres-style check: false (and *error set) instead of throwing.
  bool IsValid(std::string* error) const;

  double diameter(int species) const { return species == kSmall ? size_ratio : 1.0; }
  double mass(int species) const {
    return species == kSmall ? mass_ratio.value_or(size_ratio * size_ratio) : 1.0;
  }
  double number_fraction(int species) const {
    return species == kSmall ? small_fraction : 1.0 - small_fraction;
  }
  // sigma_ij of docs/kinetic-theory.md Eq. (1).
  double contact_distance(int i, int j) const;
  // Total number density n = 4 phi / (pi sum_i x_i sigma_i^2), Eq. (2).
  double number_density(double area_fraction) const;
};

// Normal restitution per pair; Eq. (3). Each value in (0, 1].
struct Restitution {
  double SS = 0.94, LS = 0.94, LL = 0.94;
  static Restitution uniform(double alpha) { return {alpha, alpha, alpha}; }
  double operator()(int i, int j) const {
    return (i == kSmall && j == kSmall) ? SS : (i == kLarge && j == kLarge) ? LL : LS;
  }
  bool elastic() const { return SS == 1.0 && LS == 1.0 && LL == 1.0; }
  void validate() const;
};

enum class DrivingModel {
  langevin,     // dv/dt = -gamma v + sqrt(2 gamma T_b / m_i) xi   (Eq. 4)
  white_noise,  // dv/dt = sqrt(2 gamma T_b / m_i) xi, no friction (Eq. 5)
};

struct Driving {
  DrivingModel model = DrivingModel::langevin;
  double gamma = 1.0;              // friction rate (or noise-strength scale), >= 0
  double bath_temperature = 25.0;  // T_b, > 0
  // Delta model (Brito, Risso & Soto, PRE 87, 022209 (2013)): every collision adds 2 Delta to the
  // normal relative velocity, g'.n = -alpha g.n + 2 Delta (the energy a vibrated monolayer feeds
  // into the horizontal motion). >= 0; with Delta > 0 the bath may be switched off (gamma = 0).
  double delta = 0.0;
  void validate() const;
};

std::string to_string(ContactRule rule);
std::string to_string(DrivingModel model);

// The S1 crystal (a square lattice of L with one S at each cell centre; one L and one
// S per cell of area a^2), docs/kinetic-theory.md Eq. (29).
// Lattice constant at area fraction phi: a = sqrt(pi (sigma_S^2 + sigma_L^2) / (4 phi)).
double s1_lattice_constant(const Mixture& mixture, double area_fraction);
// Close packing: a_cp = max(sigma_LL, sqrt(2) sigma_LS) (L-L touch, or the centred S
// touches its four L), phi_cp the area fraction there.
struct S1ClosePacking {
  double lattice_constant = 0;  // a_cp
  double area_fraction = 0;     // phi_cp
  std::string limiting_pair;    // "LL", "LS" or "LL+LS" (both touch)
};
S1ClosePacking s1_close_packing(const Mixture& mixture);

// The particle numbers of a simulation of N disks: N_S = round(x_S N), N_L = N - N_S (the
// sampler's and the DSMC's rule). x_S = 0 or 1 exactly is one component; any other x_S asks
// for a mixture, so a species rounded away (x_S N < 1/2) is a ParameterError naming xs.
// (The theory's x_S -> 0 is the tracer limit; a simulation of it needs N_S >= 1.)
std::array<std::size_t, 2> species_counts(double small_fraction, std::size_t N);

}  // namespace granmix
