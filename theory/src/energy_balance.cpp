#include "granmix/theory/energy_balance.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>

#include "granmix/theory/errors.hpp"

namespace granmix::theory {

namespace {
// x^{-1/3} to ~1e-3 from a bit-level first guess and one Newton step, without libm's
// cbrt (which dominated the guess). Only a starting point depends on it, never a result.
double approximate_inverse_cbrt(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = 0x553ef0ff289dd796ULL - bits / 3;  // exponent / -3, with a tuned mantissa offset
  double r;
  std::memcpy(&r, &bits, sizeof r);
  r *= (4.0 - x * r * r * r) * (1.0 / 3.0);  // one Newton step on r^-3 = x: ~1e-3
  return r;
}
}  // namespace

EnergyBalance::EnergyBalance(const Mixture& mixture, double area_fraction,
                             const Restitution& restitution, const Driving& driving,
                             const ContactValues& chi)
    : mixture_(mixture), area_fraction_(area_fraction), restitution_(restitution),
      driving_(driving), chi_(chi) {
  mixture_.validate();
  restitution_.validate();
  driving_.validate();
  chi_.validate();
  if (!std::isfinite(area_fraction) || !(area_fraction > 0.0 && area_fraction < 1.0))
    throw ParameterError("phi", area_fraction, "(0, 1)");
  const double n = mixture_.number_density(area_fraction);
  for (int i = 0; i < kSpecies; ++i) density_[i] = n * mixture_.number_fraction(i);
  const double sqrt_2pi = std::sqrt(2.0 * std::numbers::pi);
  for (int i = 0; i < kSpecies; ++i) {
    for (int j = 0; j < kSpecies; ++j) {
      const double mi = mixture_.mass(i), mj = mixture_.mass(j);
      const double mu_ij = mi / (mi + mj), mu_ji = mj / (mi + mj);
      const double alpha = restitution_(i, j);
      pair_[i][j] = {sqrt_2pi * density_[j] * mixture_.contact_distance(i, j) * chi_(i, j) * mu_ij * mu_ji,
                     1.0 - alpha * alpha, 2.0 * (1.0 + alpha), 1.0 / mi, 1.0 / mj, mj};
    }
  }
  // With T_S = T_L = T every Gamma_ij = c_ij T^{3/2} (the B term vanishes):
  // the x-weighted loss is C T^{3/2} (Eq. 16).
  equal_temperature_loss_ = 0.0;
  for (int i = 0; i < kSpecies; ++i)
    for (int j = 0; j < kSpecies; ++j) {
      const PairCoefficients& c = pair_[i][j];
      const double s2_per_T = c.inv_mi + c.inv_mj;
      equal_temperature_loss_ += mixture_.number_fraction(i) * c.K * c.A * c.mj * s2_per_T * std::sqrt(s2_per_T);
    }
}

double EnergyBalance::collisional_loss_rate(int i, int j, const Temperatures& T) const {
  const PairCoefficients& c = pair_[i][j];
  const double s2 = T[i] * c.inv_mi + T[j] * c.inv_mj;  // s_ij^2, Eq. (7)
  return c.K * std::sqrt(s2) * (c.A * c.mj * s2 + c.B * (T[i] - T[j]));
}

double EnergyBalance::collisional_loss_rate(int i, const Temperatures& T) const {
  double sum = 0.0;
  for (int j = 0; j < kSpecies; ++j) sum += collisional_loss_rate(i, j, T);
  return sum;
}

double EnergyBalance::bath_input_rate(int i, const Temperatures& T) const {
  const double input = 2.0 * driving_.gamma * driving_.bath_temperature;
  return driving_.model == DrivingModel::langevin ? input - 2.0 * driving_.gamma * T[i] : input;
}

Temperatures EnergyBalance::time_derivative(const Temperatures& T) const {
  return {bath_input_rate(kSmall, T) - collisional_loss_rate(kSmall, T),
          bath_input_rate(kLarge, T) - collisional_loss_rate(kLarge, T)};
}

Jacobian2 EnergyBalance::jacobian(const Temperatures& T) const {
  Jacobian2 J{};
  for (int i = 0; i < kSpecies; ++i) {
    if (driving_.model == DrivingModel::langevin) J[i][i] -= 2.0 * driving_.gamma;
    for (int j = 0; j < kSpecies; ++j) {
      const PairCoefficients& c = pair_[i][j];
      const double s2 = T[i] * c.inv_mi + T[j] * c.inv_mj;
      const double s = std::sqrt(s2);
      const double bracket = c.A * c.mj * s2 + c.B * (T[i] - T[j]);
      // Eq. (15): partial derivatives of Gamma_ij in its two arguments.
      const double d_first = c.K * (0.5 * bracket * c.inv_mi / s + s * (c.A * c.mj * c.inv_mi + c.B));
      const double d_second = c.K * (0.5 * bracket * c.inv_mj / s + s * (c.A - c.B));
      J[i][i] -= d_first;
      J[i][j] -= d_second;  // for j == i both arguments are T_i: the sum is the total derivative
    }
  }
  return J;
}

void EnergyBalance::evaluate(const Temperatures& T, Temperatures& F, Jacobian2* J) const {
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
}

double EnergyBalance::collision_frequency(int i, int j, const Temperatures& T) const {
  // omega_ij = 2 n_j sigma_ij chi_ij <|g|> with <|g|> = sqrt(pi/2) s_ij, Eq. (9).
  const double s2 = T[i] / mixture_.mass(i) + T[j] / mixture_.mass(j);
  return 2.0 * density_[j] * mixture_.contact_distance(i, j) * chi_(i, j) *
         std::sqrt(0.5 * std::numbers::pi * s2);
}

bool EnergyBalance::has_steady_state(std::string* reason) const {
  if (driving_.gamma == 0.0) {
    if (reason) *reason = "gamma = 0: no energy input, the mixture cools forever (homogeneous cooling state, see `granmix hcs`)";
    return false;
  }
  if (driving_.model == DrivingModel::white_noise) {
    bool dissipates = false;
    for (int i = 0; i < kSpecies; ++i)
      for (int j = 0; j < kSpecies; ++j)
        if (pair_[i][j].K > 0.0 && pair_[i][j].A > 0.0) dissipates = true;
    if (!dissipates) {
      if (reason) *reason = "white-noise thermostat without dissipative collisions (alpha = 1 or chi = 0): the temperature grows without bound";
      return false;
    }
  }
  return true;
}

double EnergyBalance::equal_temperature_guess() const {
  const double C = equal_temperature_loss_;
  const double Tb = driving_.bath_temperature, g2 = 2.0 * driving_.gamma;
  if (C <= 0.0) return Tb;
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
  double z = kappa > 1.0 ? approximate_inverse_cbrt(kappa) : 1.0;
  for (int k = 0; k < 2; ++k) {
    const double f = (kappa * z + 1.0) * z * z - 1.0;
    const double df = (3.0 * kappa * z + 2.0) * z;
    z -= f / df;
  }
  const double y = sqrt_Tb * z;
  return y * y;
}

}  // namespace granmix::theory
