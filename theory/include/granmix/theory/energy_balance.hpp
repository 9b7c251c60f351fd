#pragma once
// The per-species energy balance of docs/kinetic-theory.md:
//   dT_i/dt = P_i(T_i) - sum_j Gamma_ij(T_i, T_j)          (Eq. 14)
// with the bath input P_i (Eqs. 4-5) and the collisional loss rate Gamma_ij
// (Eq. 12) for Maxwellian velocity distributions at T_i and T_j.
#include <array>

#include "granmix/theory/mixture.hpp"

namespace granmix::theory {

using Temperatures = std::array<double, kSpecies>;   // {T_S, T_L}
using Jacobian2 = std::array<std::array<double, kSpecies>, kSpecies>;

// One state point: everything the temperature equations need, with the
// prefactors of Eq. (12) computed once (a solve then costs a few flops).
class EnergyBalance {
 public:
  // Validates every input; throws granmix::ParameterError.
  EnergyBalance(const Mixture& mixture, double area_fraction, const Restitution& restitution,
                const Driving& driving, const ContactValues& chi);

  // Gamma_ij(T_i, T_j): rate of change of T_i lost to collisions with species j, Eq. (12).
  // Negative when species i gains energy (a cold species heated by a hot one).
  double collisional_loss_rate(int i, int j, const Temperatures& T) const;
  // sum_j Gamma_ij: total collisional loss rate of species i.
  double collisional_loss_rate(int i, const Temperatures& T) const;
  // P_i: energy input rate from the bath, Eq. (4) or (5).
  double bath_input_rate(int i, const Temperatures& T) const;
  // F_i = dT_i/dt, Eq. (14).
  Temperatures time_derivative(const Temperatures& T) const;
  // dF_i/dT_k, analytic (Eq. 15).
  Jacobian2 jacobian(const Temperatures& T) const;
  // Fast path of the Newton solver: F (Eq. 14) and, if J != nullptr, its
  // Jacobian (Eq. 15) in one pass sharing the three distinct s_ij.
  void evaluate(const Temperatures& T, Temperatures& F, Jacobian2* J) const;
  // Collision frequency of one i particle with j particles, Eq. (9).
  double collision_frequency(int i, int j, const Temperatures& T) const;

  // Whether a positive steady state exists: Langevin needs gamma > 0; the
  // white-noise thermostat also needs some inelasticity to remove the energy.
  bool has_steady_state(std::string* reason = nullptr) const;

  // Steady-state guess with T_S = T_L = T solving the x-weighted balance
  // (a cubic in sqrt(T), Eq. 16); an upper bound that Newton refines quickly.
  double equal_temperature_guess() const;

  // Energy scale of the residual: 2 gamma T_b (bath input at T = 0).
  double input_scale() const { return 2.0 * driving_.gamma * driving_.bath_temperature; }

  const Mixture& mixture() const { return mixture_; }
  const Driving& driving() const { return driving_; }
  const Restitution& restitution() const { return restitution_; }
  const ContactValues& contact_values() const { return chi_; }
  double area_fraction() const { return area_fraction_; }
  double number_density(int species) const { return density_[species]; }

 private:
  struct PairCoefficients {
    double K;      // sqrt(2 pi) n_j sigma_ij chi_ij mu_ij mu_ji
    double A;      // 1 - alpha_ij^2
    double B;      // 2 (1 + alpha_ij)
    double inv_mi, inv_mj, mj;
  };
  Mixture mixture_;
  double area_fraction_;
  Restitution restitution_;
  Driving driving_;
  ContactValues chi_;
  std::array<double, kSpecies> density_{};
  std::array<std::array<PairCoefficients, kSpecies>, kSpecies> pair_{};
  double equal_temperature_loss_ = 0.0;  // C of Eq. (16)
};

}  // namespace granmix::theory
