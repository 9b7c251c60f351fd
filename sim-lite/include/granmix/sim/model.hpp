#pragma once
// The sampled model (docs/sampler.md §1): N_S small and N_L large hard disks in a
// periodic Lx x Ly box, inelastic collisions (docs/kinetic-theory.md Eq. 3) and a
// Langevin bath applied as exact Ornstein-Uhlenbeck kicks every bath_interval.
// Same units and conventions as granmix::theory: sigma_L = m_L = 1, k_B = 1.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "granmix/core/errors.hpp"
#include "granmix/core/model.hpp"

namespace granmix::sim {

using granmix::kLarge;
using granmix::kSmall;

// Bad input is granmix::ParameterError (core/errors.hpp), as in the theory.
// A physical or numerical failure during a run (overlap, inelastic collapse, jamming,
// a corrupt checkpoint): the NoSolution category (exit 3).
class SimulationError : public granmix::NoSolution {
 public:
  using granmix::NoSolution::NoSolution;
};

// When the bath's kicks happen (docs/sampler.md §3). `staggered`: each particle at its own
// times (k + u_i) dt, u_i a fixed random phase; `synchronous`: every particle at k dt, all
// kicked and re-predicted together (about half the cost of a kick, but every snapshot sees
// the whole system at one phase of the kick cycle).
enum class KickSchedule : std::uint8_t { staggered = 0, synchronous = 1 };
std::string to_string(KickSchedule schedule);
// "staggered" or "synchronous"; throws ParameterError naming `parameter` otherwise.
KickSchedule parse_kick_schedule(const std::string& name, const std::string& parameter = "kick-schedule");

struct ModelParameters {
  double size_ratio = 0.476;          // q = sigma_S / sigma_L, (0, 1]
  std::optional<double> mass_ratio;   // m_S / m_L, default q^2
  std::optional<double> sigma_LS;     // default sqrt(q) (non-additive geometric rule)
  bool additive = false;              // sigma_LS = (1 + q) / 2
  std::array<double, 3> alpha{0.94, 0.94, 0.94};  // restitution SS, LS, LL; (0, 1]
  double gamma = 1.0;                 // bath friction rate; 0 = no bath (NVE / free cooling)
  double bath_temperature = 25.0;     // T_b > 0
  double bath_interval = 0.01;        // dt of the OU kicks, > 0
  KickSchedule kick_schedule = KickSchedule::staggered;
  // Delta model (docs/kinetic-theory.md Eq. 40): every collision adds 2 Delta to the normal
  // relative velocity. >= 0; with Delta > 0, gamma = 0 is a driven (not cooling) system.
  double delta = 0.0;
  // Collisions with |normal relative velocity| below this (in units of
  // sqrt(T_b / m_L)) are elastic: the inelastic-collapse guard (docs/sampler.md §4).
  double elastic_threshold = 1e-7;

  // The shared part (q, mass ratio, sigma_LS, alpha, gamma, T_b) is validated by
  // granmix::Mixture / Restitution / Driving; the rest here. Throws ParameterError.
  void validate() const;
  // gamma dt <= 0.01 when the collisions dissipate (some alpha < 1, or Delta > 0): there the
  // kicks' bias on T is negligible (docs/sampler.md §3); at alpha = 1 any dt is exact. Throws
  // ParameterError naming dt unless `allow_large`. Not part of validate(): a checkpoint of a
  // run that was allowed a large dt must still restore.
  void check_bath_interval(bool allow_large = false) const;
  granmix::Mixture mixture() const;  // x_S is the configuration's, not the model's: 0.5 here
  granmix::Restitution restitution() const { return {alpha[0], alpha[1], alpha[2]}; }
  granmix::Driving driving() const { return {granmix::DrivingModel::langevin, gamma, bath_temperature, delta}; }
  double diameter(int species) const { return species == kSmall ? size_ratio : 1.0; }
  double mass(int species) const { return species == kSmall ? mass_ratio.value_or(size_ratio * size_ratio) : 1.0; }
  double contact_distance(int a, int b) const { return mixture().contact_distance(a, b); }
  double restitution(int a, int b) const { return alpha[a + b]; }  // 0 SS, 1 LS, 2 LL
  double max_contact_distance() const;
};

// Positions, velocities and species of every disk, plus the box. Positions are in
// [0, Lx) x [0, Ly). `id` is a permanent label (RNG streams are keyed on it).
struct Configuration {
  double Lx = 0, Ly = 0;
  double time = 0;
  std::vector<std::uint8_t> species;
  std::vector<double> x, y, vx, vy;
  // When a trajectory file carries them (docs/sampler.md §9): the total pressure (GSD: HOOMD's
  // logged ThermodynamicQuantities/pressure; extended XYZ: a `pressure` key), or its
  // configurational (virial) part P - n T (extended XYZ: ASE's `stress`, -(s_xx + s_yy)/2).
  std::optional<double> pressure, virial_pressure;
  // The disks' radii per species (S, L) when the file gives them (an extended-XYZ `radius` column;
  // 0 for a species absent from it): read_xyz checks them against the model.
  std::optional<std::array<double, 2>> radius;
  std::size_t size() const { return species.size(); }
  std::size_t count(int s) const;
  double area_fraction(const ModelParameters& model) const;
};

// Pair index of a species pair: 0 SS, 1 LS, 2 LL.
inline int pair_index(int a, int b) { return a + b; }

}  // namespace granmix::sim
