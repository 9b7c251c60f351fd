#pragma once
// Time dependence of the temperatures (docs/kinetic-theory.md §6): the
// transient T_i(t) of Eq. (14) after a change of driving, integrated with
// SUNDIALS CVODE, and the homogeneous cooling state (gamma = 0, Haff's law).
#include <string>
#include <vector>

#include "granmix/theory/energy_balance.hpp"

namespace granmix::theory {

struct TransientOptions {
  double relative_tolerance = 1e-10;
  // Absolute tolerance as a fraction of max(T_i(0), T_b).
  double absolute_tolerance = 1e-14;
  long max_steps = 1000000;
  void validate() const;  // throws granmix::ParameterError
  bool IsValid(std::string* error) const;
};

struct TemperatureHistory {
  bool success = false;
  std::string message;
  std::vector<double> times;
  std::vector<Temperatures> temperatures;  // one {T_S, T_L} per output time
  long steps = 0;                          // internal CVODE steps
};

// Integrates dT_i/dt = F_i(T) (Eq. 14) from T(0) = initial through the
// increasing output times (>= 0). The driving inside `balance` applies for t > 0,
// so "a change of driving" is: start from the old steady state, pass the new balance.
TemperatureHistory integrate_temperatures(const EnergyBalance& balance, const Temperatures& initial,
                                          const std::vector<double>& output_times,
                                          const TransientOptions& options = {});

// Homogeneous cooling state (no bath): both temperatures decay by Haff's law
// with a fixed ratio T_S / T_L where the two cooling rates are equal (Eq. 23).
struct CoolingState {
  double temperature_ratio = 1.0;  // T_S / T_L
  // zeta_i(T) = Gamma_i / T_i = cooling_coefficient * sqrt(T_L)  (Eq. 24)
  double cooling_coefficient = 0.0;
};
// The bath inside `balance` is ignored (gamma is treated as 0).
CoolingState homogeneous_cooling_state(const EnergyBalance& balance);

// Haff's law, Eq. (25): T(t) = T0 / (1 + zeta0 t / 2)^2 with zeta0 = zeta(T0).
double haff_temperature(double initial_temperature, double initial_cooling_rate, double time);

}  // namespace granmix::theory
