#pragma once
// The per-species energy balance of docs/kinetic-theory.md:
//   dT_i/dt = P_i(T_i) - sum_j Gamma_ij(T_i, T_j)          (Eq. 14)
// with the bath input P_i (Eqs. 4-5) and the collisional loss rate Gamma_ij
// (Eq. 12) for Maxwellian velocity distributions at T_i and T_j.
#include <array>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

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
  // Mean energy one i particle loses per collision with a j particle: Gamma_ij / omega_ij (Eq. 38).
  double energy_loss_per_collision(int i, int j, const Temperatures& T) const;
  // Collisional cooling rate of species i: zeta_i = sum_j Gamma_ij / T_i (Eq. 38).
  double cooling_rate(int i, const Temperatures& T) const;
  // Enskog pressure, kinetic plus collisional transfer (Eq. 39), and Z = P / (n T), T = x_S T_S + x_L T_L.
  double pressure(const Temperatures& T) const;
  double compressibility_factor(const Temperatures& T) const;

  // Whether a positive steady state exists: Langevin needs gamma > 0; the
  // white-noise thermostat also needs some inelasticity to remove the energy.
  bool has_steady_state(std::string* reason = nullptr) const;

  // Steady-state guess with T_S = T_L = T solving the x-weighted balance
  // (a cubic in sqrt(T), Eq. 16); an upper bound that Newton refines quickly.
  double equal_temperature_guess() const;

  // Energy scale of the residual: 2 gamma T_b (bath input at T = 0), plus with the Delta model
  // the collisional injection D2 s at the equal-temperature guess (Eq. 40).
  double input_scale() const { return input_scale_; }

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
    // Delta model (Eq. 40): Gamma_ij -= D1 (mu_ji (1 + alpha_ij) s^2 - T_i/m_i) + D2 s.
    double D1 = 0;  // 2 pi n_j sigma_ij chi_ij m_i mu_ji Delta
    double D2 = 0;  // 4 sqrt(pi/2) n_j sigma_ij chi_ij m_i mu_ji^2 Delta^2
    double muA = 0; // mu_ji (1 + alpha_ij)
  };
  bool has_delta_ = false;
  double input_scale_ = 0.0;
  Mixture mixture_;
  double area_fraction_;
  Restitution restitution_;
  Driving driving_;
  ContactValues chi_;
  std::array<double, kSpecies> density_{};
  std::array<std::array<PairCoefficients, kSpecies>, kSpecies> pair_{};
  double equal_temperature_loss_ = 0.0;  // C of Eq. (16)
  double delta_equal_temperature_guess() const;  // Eq. (41)
};

namespace detail {
// x^{-1/3} to ~1e-3 from a bit-level first guess and one Newton step, without libm's
// cbrt (which dominated the guess). Only a starting point depends on it, never a result.
inline double approximate_inverse_cbrt(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = 0x553ef0ff289dd796ULL - bits / 3;  // exponent / -3, with a tuned mantissa offset
  double r;
  std::memcpy(&r, &bits, sizeof r);
  r *= (4.0 - x * r * r * r) * (1.0 / 3.0);  // one Newton step on r^-3 = x: ~1e-3
  return r;
}
}  // namespace detail

// Defined here so that the Newton fast path can inline them (docs Eqs. 12, 15, 16).
inline double EnergyBalance::equal_temperature_guess() const {
  const double C = equal_temperature_loss_;
  const double Tb = driving_.bath_temperature, g2 = 2.0 * driving_.gamma;
  if (C <= 0.0) return Tb;
  if (has_delta_) return delta_equal_temperature_guess();
  if (driving_.model == DrivingModel::white_noise) {
    const double y = std::cbrt(g2 * Tb / C);
    return y * y;
  }
  // Eq. (16): C y^3 + 2 gamma y^2 = 2 gamma T_b. With y = sqrt(T_b) z this is
  // kappa z^3 + z^2 = 1, kappa = C sqrt(T_b) / (2 gamma): z in (0, 1] depends on
  // kappa alone. The cubic is convex for z > 0, so Newton from the upper bound
  // min(1, kappa^{-1/3}) decreases monotonically onto the root; two steps give
  // < 0.3%, plenty for a guess (the species' temperatures differ from it by more).
  const double sqrt_Tb = std::sqrt(Tb);
  const double kappa = C * sqrt_Tb / g2;
  double z = kappa > 1.0 ? detail::approximate_inverse_cbrt(kappa) : 1.0;
  for (int k = 0; k < 2; ++k) {
    const double f = (kappa * z + 1.0) * z * z - 1.0;
    const double df = (3.0 * kappa * z + 2.0) * z;
    z -= f / df;
  }
  const double y = sqrt_Tb * z;
  return y * y;
}


inline void EnergyBalance::evaluate(const Temperatures& T, Temperatures& F, Jacobian2* J) const {
  // Hot path of the Newton solver. s_SL = s_LS, so three square roots serve the
  // four pairs; the three 1/s^2 of the Jacobian come from one division.
  const PairCoefficients &SS = pair_[0][0], &SL = pair_[0][1], &LS = pair_[1][0], &LL = pair_[1][1];
  const double s2_SS = 2.0 * T[0] * SS.inv_mi;
  const double s2_SL = T[0] * SL.inv_mi + T[1] * SL.inv_mj;
  const double s2_LL = 2.0 * T[1] * LL.inv_mi;
  const double s_SS = std::sqrt(s2_SS), s_SL = std::sqrt(s2_SL), s_LL = std::sqrt(s2_LL);
  const double dT = T[0] - T[1];
  // Gamma_ij = K s (A m_j s^2 + B (T_i - T_j)), Eq. (12); self pairs have T_i = T_j.
  const double br_SS = SS.A * SS.mj * s2_SS, br_LL = LL.A * LL.mj * s2_LL;
  const double br_SL = SL.A * SL.mj * s2_SL + SL.B * dT;
  const double br_LS = LS.A * LS.mj * s2_SL - LS.B * dT;
  const double input = 2.0 * driving_.gamma * driving_.bath_temperature;
  const bool langevin = driving_.model == DrivingModel::langevin;
  const double friction = langevin ? 2.0 * driving_.gamma : 0.0;
  F[0] = input - friction * T[0] - SS.K * s_SS * br_SS - SL.K * s_SL * br_SL;
  F[1] = input - friction * T[1] - LL.K * s_LL * br_LL - LS.K * s_SL * br_LS;
  if (has_delta_) {
    // Eq. (40): the injection D1 (mu (1 + alpha) s^2 - T_i/m_i) + D2 s of each pair.
    F[0] += SS.D1 * (SS.muA * s2_SS - T[0] * SS.inv_mi) + SS.D2 * s_SS + SL.D1 * (SL.muA * s2_SL - T[0] * SL.inv_mi) +
            SL.D2 * s_SL;
    F[1] += LL.D1 * (LL.muA * s2_LL - T[1] * LL.inv_mi) + LL.D2 * s_LL + LS.D1 * (LS.muA * s2_SL - T[1] * LS.inv_mi) +
            LS.D2 * s_SL;
  }
  if (!J) return;
  // Eq. (15). For a self pair both arguments are T_i: dGamma_ii/dT_i = 3 K A m_i s^3 / (2 T_i) = 3 K A s.
  const double inv_s2_SL = 1.0 / s2_SL;
  const double inv_s_SL = s_SL * inv_s2_SL;
  const double h_SL = 0.5 * br_SL * inv_s_SL, h_LS = 0.5 * br_LS * inv_s_SL;
  (*J)[0][0] = -friction - 3.0 * SS.K * SS.A * s_SS -
               SL.K * (h_SL * SL.inv_mi + s_SL * (SL.A * SL.mj * SL.inv_mi + SL.B));
  (*J)[0][1] = -SL.K * (h_SL * SL.inv_mj + s_SL * (SL.A - SL.B));
  (*J)[1][1] = -friction - 3.0 * LL.K * LL.A * s_LL -
               LS.K * (h_LS * LS.inv_mi + s_SL * (LS.A * LS.mj * LS.inv_mi + LS.B));
  (*J)[1][0] = -LS.K * (h_LS * LS.inv_mj + s_SL * (LS.A - LS.B));
  if (has_delta_) {
    // d/dT of D1 (muA s^2 - T_i/m_i) + D2 s; a self pair has s^2 = 2 T_i/m_i.
    (*J)[0][0] += SS.D1 * (2.0 * SS.muA - 1.0) * SS.inv_mi + SS.D2 * SS.inv_mi / s_SS +
                  SL.D1 * (SL.muA - 1.0) * SL.inv_mi + 0.5 * SL.D2 * SL.inv_mi * inv_s_SL;
    (*J)[0][1] += SL.D1 * SL.muA * SL.inv_mj + 0.5 * SL.D2 * SL.inv_mj * inv_s_SL;
    (*J)[1][1] += LL.D1 * (2.0 * LL.muA - 1.0) * LL.inv_mi + LL.D2 * LL.inv_mi / s_LL +
                  LS.D1 * (LS.muA - 1.0) * LS.inv_mi + 0.5 * LS.D2 * LS.inv_mi * inv_s_SL;
    (*J)[1][0] += LS.D1 * LS.muA * LS.inv_mj + 0.5 * LS.D2 * LS.inv_mj * inv_s_SL;
  }
}

}  // namespace granmix::theory
