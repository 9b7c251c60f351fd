#pragma once
// First Sonine correction to the Maxwellian energy balance (docs/kinetic-theory.md §8):
// each species' velocity distribution is f_i = f_M,i [1 + a_i S_2(c_i^2)], c_i^2 = m_i v^2 / (2 T_i),
// S_2(x) = x^2/2 - 2x + 1 (2D), a_i = <v^4>_i / (2 <v^2>_i^2) - 1 the excess kurtosis.
// The temperature balance (Eq. 14) gains the fourth-moment balance of each species
// (Eqs. 34-35); every collisional moment is kept to first order in a_S, a_L (Eq. 33).
#include <array>
#include <memory>
#include <string>

#include "granmix/theory/energy_balance.hpp"
#include "granmix/theory/steady_state.hpp"

namespace granmix::theory {

using SonineCoefficients = std::array<double, kSpecies>;  // {a_2,S, a_2,L}

// The moments of one pair's collision operator, per particle of species i (Eq. 32):
//   rate of psi = n_j sigma_ij chi_ij s_ij^(1+p) [c0(lambda) + a_i ci(lambda) + a_j cj(lambda)],
// lambda = (T_i/m_i) / s_ij^2, p = 0 (collision frequency), 2 (d<v^2>/dt), 4 (d<v^4>/dt).
struct PairMomentCoefficients {
  double own = 0.0, partner = 0.0, maxwellian = 0.0;  // ci, cj, c0
};
struct PairMoments {
  PairMomentCoefficients frequency, second, fourth;
};
// Evaluated by exact Gauss quadrature of Eq. (32) at one lambda for the pair's
// A = mu_ji (1 + alpha_ij) and, in the Delta model, B = 2 mu_ji Delta / s_ij (Eq. 42);
// the reference path the fast polynomial is checked against.
PairMoments pair_moments_by_quadrature(double A, double lambda, double B = 0.0);

class SonineBalance {
 public:
  // The same state point as the Maxwellian balance (mixture, phi, alpha, bath, chi).
  explicit SonineBalance(const EnergyBalance& maxwellian);

  // Per particle of species i, from collisions with species j (Eq. 32):
  double collision_frequency(int i, int j, const Temperatures& T, const SonineCoefficients& a) const;
  // Gamma_ij = -(m_i/2) d<v^2>_i/dt|_j; equals Eq. (12) at a = 0.
  double collisional_loss_rate(int i, int j, const Temperatures& T, const SonineCoefficients& a) const;
  // d<v^4>_i/dt|_j.
  double fourth_moment_rate(int i, int j, const Temperatures& T, const SonineCoefficients& a) const;

  // The a_i that make both fourth-moment balances stationary at the temperatures T:
  // under the bath (Eq. 34) or, for cooling_state, in the scaled cooling state (Eq. 36).
  // Linear in a (Eq. 33), so one 2x2 solve. Throws NoSolution if the system is singular.
  SonineCoefficients stationary_cumulants(const Temperatures& T, bool cooling_state = false) const;

  // dT_i/dt (Eq. 14 with Gamma_ij at a).
  Temperatures time_derivative(const Temperatures& T, const SonineCoefficients& a) const;
  // dT_i/dt at the a_i of stationary_cumulants(T) (Eq. 35): the residual the steady state
  // zeroes; each pair's moments evaluated once (the solver's hot path). *a receives the a_i.
  Temperatures eliminated_time_derivative(const Temperatures& T, SonineCoefficients* a = nullptr) const;

  const EnergyBalance& maxwellian() const { return maxwellian_; }

 private:
  using Coefficients = std::array<std::array<double, 7>, 6>;  // six linear parts x powers of t = 2 lambda - 1
  struct Pair {
    // Coefficients of the six linear parts (second, fourth) x (c0, ci, cj) in powers of
    // t = 2 lambda - 1 (Eq. 33); with the Delta model one set per power of B = 2 mu_ji Delta / s
    // (Eq. 42), shared with the per-thread cache.
    // (*table)[0]: the polynomials at B = 0; [1..4] the Delta model's powers of B. Points into
    // tables_ (shared with the per-thread cache, not copied: a balance is built once per solve).
    const std::array<Coefficients, 5>* table = nullptr;
    bool with_delta = false;
    bool self = false;         // lambda = 1/2 always: at_half replaces the sums
    std::array<double, 6> at_half;
    double prefactor = 0.0;    // n_j sigma_ij chi_ij
    double delta_scale = 0.0;  // 2 mu_ji Delta: B = delta_scale / s
  };
  double inverse_mass_[kSpecies]{};
  struct Evaluated {
    double s = 0, second[3]{}, fourth[3]{};  // c0, ci, cj at the pair's lambda
  };
  Evaluated evaluate(int i, int j, const Temperatures& T) const;
  SonineCoefficients solve_cumulants(const Evaluated (&e)[kSpecies][kSpecies], const Temperatures& T, bool cooling) const;

  // The solver's hot path without the Delta model (Eq. 35), everything that does not depend on T
  // folded in once: cross[r][q][k] = n_j sigma_ij chi_ij x coefficient q of t^k for r = SL, LS
  // (LS with (-1)^k, so both use the powers of t = (T_S/m_S - T_L/m_L)/s^2); self[i][q] the
  // self pair's constants (lambda = 1/2) times the prefactor.
  struct FastPath {
    double cross[2][6][7];
    double self[2][6];
    double half_mass[2];
    double friction = 0.0;  // 32 gamma for the Langevin bath, 0 for white noise
  };
  SonineCoefficients fast_residual(const Temperatures& T, Temperatures& F) const;

  EnergyBalance maxwellian_;
  std::shared_ptr<const void> tables_;  // keeps every Pair::table alive
  // Not value-initialised: the constructor sets every member it reads (zeroing ~2 kB per solve
  // cost a fifth of a Sonine solve).
  std::array<std::array<Pair, kSpecies>, kSpecies> pair_;
  FastPath fast_;
};

struct SonineSummary {
  Termination termination = Termination::failure;  // granmix/core/termination.hpp
  Temperatures temperatures{};        // {T_S, T_L}
  SonineCoefficients cumulants{};     // {a_2,S, a_2,L}
  Temperatures maxwellian{};          // the zeroth order (Eq. 14 alone), the starting point
  double mean_temperature = 0.0;      // x_S T_S + x_L T_L
  int iterations = 0;
  double residual_norm = 0.0;         // max_i |F_i| / (2 gamma T_b)
  std::string message;

  double T_S() const { return temperatures[kSmall]; }
  double T_L() const { return temperatures[kLarge]; }
  bool converged() const { return termination == Termination::converged; }
  std::string BriefReport() const;
};

// Steady state of Eqs. (14) and (34) together: Newton on ln T_i, the a_i eliminated
// exactly at each T (they enter linearly). Starts from the Maxwellian solution.
// Throws NoSolution when no steady state exists (as steady_state_temperatures).
SonineSummary sonine_steady_state(const EnergyBalance& balance, const SolverOptions& options = {});

// Homogeneous cooling state with the first Sonine correction (Eq. 36): T_S/T_L and a_i.
struct SonineCoolingState {
  double temperature_ratio = 1.0;  // T_S / T_L
  SonineCoefficients cumulants{};
  double cooling_coefficient = 0.0;  // zeta = cooling_coefficient * sqrt(T_L)
};
SonineCoolingState sonine_homogeneous_cooling_state(const EnergyBalance& balance);

}  // namespace granmix::theory
