#include "granmix/theory/energy_balance.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>

#include "granmix/core/errors.hpp"

namespace granmix::theory {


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
      const double contact = density_[j] * mixture_.contact_distance(i, j) * chi_(i, j);
      const double delta = driving_.delta;
      pair_[i][j] = {sqrt_2pi * contact * mu_ij * mu_ji, 1.0 - alpha * alpha, 2.0 * (1.0 + alpha), 1.0 / mi, 1.0 / mj, mj,
                     // Eq. (40): the Delta model's injection
                     2.0 * std::numbers::pi * contact * mi * mu_ji * delta,
                     4.0 * std::sqrt(0.5 * std::numbers::pi) * contact * mi * mu_ji * mu_ji * delta * delta,
                     mu_ji * (1.0 + alpha)};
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
  has_delta_ = driving_.delta > 0.0;
  input_scale_ = 2.0 * driving_.gamma * driving_.bath_temperature;
  if (has_delta_) {
    const double T = delta_equal_temperature_guess();
    for (int i = 0; i < kSpecies; ++i)
      for (int j = 0; j < kSpecies; ++j) {
        const PairCoefficients& c = pair_[i][j];
        input_scale_ += mixture_.number_fraction(i) * c.D2 * std::sqrt(T * (c.inv_mi + c.inv_mj));
      }
  }
}

double EnergyBalance::delta_equal_temperature_guess() const {
  // Eq. (41): with T_S = T_L = T = y^2 the x-weighted balance is
  // 2 gamma (T_b - y^2) - C y^3 + E1 y^2 + E2 y = 0 (C of Eq. 16, E1, E2 from Eq. 40);
  // the left side falls from 2 gamma T_b >= 0 at y = 0 to -inf: bisection on its root.
  double E1 = 0.0, E2 = 0.0;
  for (int i = 0; i < kSpecies; ++i)
    for (int j = 0; j < kSpecies; ++j) {
      const PairCoefficients& c = pair_[i][j];
      const double x = mixture_.number_fraction(i), s2_per_T = c.inv_mi + c.inv_mj;
      E1 += x * c.D1 * (c.muA * s2_per_T - c.inv_mi);
      E2 += x * c.D2 * std::sqrt(s2_per_T);
    }
  const double C = equal_temperature_loss_, g2 = 2.0 * driving_.gamma, Tb = driving_.bath_temperature;
  auto f = [&](double y) { return g2 * (Tb - y * y) - C * y * y * y + E1 * y * y + E2 * y; };
  if (!(C > 0.0)) return Tb;
  double lo = 0.0, hi = std::max(1.0, std::sqrt(Tb));
  for (int k = 0; k < 200 && f(hi) > 0.0; ++k) hi *= 2.0;
  if (!(f(hi) <= 0.0)) return Tb;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? lo : hi) = mid;
  }
  const double y = 0.5 * (lo + hi);
  return y > 0.0 ? y * y : Tb;
}

double EnergyBalance::collisional_loss_rate(int i, int j, const Temperatures& T) const {
  const PairCoefficients& c = pair_[i][j];
  const double s2 = T[i] * c.inv_mi + T[j] * c.inv_mj;  // s_ij^2, Eq. (7)
  const double s = std::sqrt(s2);
  const double gamma = c.K * s * (c.A * c.mj * s2 + c.B * (T[i] - T[j]));
  if (!has_delta_) return gamma;
  return gamma - c.D1 * (c.muA * s2 - T[i] * c.inv_mi) - c.D2 * s;  // Eq. (40)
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
      if (has_delta_) {
        // Eq. (40): d/dT of the injection D1 (muA s^2 - T_i/m_i) + D2 s.
        J[i][i] += c.D1 * (c.muA - 1.0) * c.inv_mi + 0.5 * c.D2 * c.inv_mi / s;
        J[i][j] += c.D1 * c.muA * c.inv_mj + 0.5 * c.D2 * c.inv_mj / s;
      }
    }
  }
  return J;
}

double EnergyBalance::collision_frequency(int i, int j, const Temperatures& T) const {
  // omega_ij = 2 n_j sigma_ij chi_ij <|g|> with <|g|> = sqrt(pi/2) s_ij, Eq. (9).
  const double s2 = T[i] / mixture_.mass(i) + T[j] / mixture_.mass(j);
  return 2.0 * density_[j] * mixture_.contact_distance(i, j) * chi_(i, j) *
         std::sqrt(0.5 * std::numbers::pi * s2);
}

double EnergyBalance::energy_loss_per_collision(int i, int j, const Temperatures& T) const {
  const double omega = collision_frequency(i, j, T);
  return omega > 0.0 ? collisional_loss_rate(i, j, T) / omega : 0.0;
}

double EnergyBalance::cooling_rate(int i, const Temperatures& T) const { return collisional_loss_rate(i, T) / T[i]; }

double EnergyBalance::pressure(const Temperatures& T) const {
  // Eq. (39): P = sum_i n_i T_i + (pi/4) sum_ij n_i n_j sigma_ij^2 chi_ij (1 + alpha_ij) (mu_ji T_i + mu_ij T_j).
  double P = 0.0;
  for (int i = 0; i < kSpecies; ++i) {
    P += density_[i] * T[i];
    for (int j = 0; j < kSpecies; ++j) {
      const double mi = mixture_.mass(i), mj = mixture_.mass(j);
      const double sigma = mixture_.contact_distance(i, j);
      P += 0.25 * std::numbers::pi * density_[i] * density_[j] * sigma * sigma * chi_(i, j) *
           (1.0 + restitution_(i, j)) * (mj * T[i] + mi * T[j]) / (mi + mj);
    }
  }
  return P;
}

double EnergyBalance::compressibility_factor(const Temperatures& T) const {
  const double n = density_[kSmall] + density_[kLarge];
  const double mean_T = mixture_.number_fraction(kSmall) * T[kSmall] + mixture_.number_fraction(kLarge) * T[kLarge];
  return pressure(T) / (n * mean_T);
}

bool EnergyBalance::has_steady_state(std::string* reason) const {
  bool dissipates = false;
  for (int i = 0; i < kSpecies; ++i)
    for (int j = 0; j < kSpecies; ++j)
      if (pair_[i][j].K > 0.0 && pair_[i][j].A > 0.0) dissipates = true;
  if (has_delta_ && driving_.gamma == 0.0) {
    // Delta model without a bath: only inelasticity removes the injected energy.
    if (!dissipates) {
      if (reason) *reason = "Delta model with alpha = 1 (or chi = 0) and no bath (gamma = 0): every collision injects energy and nothing removes it, the temperatures grow without bound";
      return false;
    }
    return true;
  }
  if (driving_.gamma == 0.0) {
    if (reason)
      *reason = dissipates ? "gamma = 0: no energy input, the mixture cools forever (homogeneous cooling state, see `granmix hcs`)"
                           : "gamma = 0 with elastic collisions (alpha = 1 or chi = 0): no bath and no losses, so the "
                             "total energy is conserved and no temperature is selected (elastic collisions equalise "
                             "T_S and T_L at whatever T the system starts with)";
    return false;
  }
  if (driving_.model == DrivingModel::white_noise) {
    if (!dissipates) {
      if (reason) *reason = "white-noise thermostat without dissipative collisions (alpha = 1 or chi = 0): the temperature grows without bound";
      return false;
    }
  }
  return true;
}


}  // namespace granmix::theory
