#pragma once
// Temperatures across branches (docs/fitting.md §3-5): T(phi) curves from fitted
// chi_ij(phi) with uncertainty bands, temperatures at coexistence, comparison of
// measured temperatures with the theory at measured chi_ij, and fits of alpha
// (optionally gamma or T_b) to measured T_S(phi), T_L(phi).
#include <functional>
#include <string>
#include <vector>

#include "granmix/core/termination.hpp"
#include "granmix/fitting/chi_fit.hpp"
#include "granmix/theory/energy_balance.hpp"

namespace granmix::fitting {

struct CurvePoint {
  double phi, T_S, T_L, T;
  double T_S_err, T_L_err, T_err;  // propagated from the chi-fit covariances
};
// Steady state along phis with chi from `model`; errors by linear propagation
// (central differences of the solution in each chi parameter). Throws on failure.
std::vector<CurvePoint> temperature_curve(const ChiBranchModel& model, const theory::Mixture& mixture,
                                          const theory::Restitution& restitution, const theory::Driving& driving,
                                          const std::vector<double>& phis);

struct Coexistence {
  CurvePoint liquid, crystal;   // fluid branch at phi_liq, S1 branch at phi_sol
  double difference = 0;        // T_crystal - T_liquid
  double difference_err = 0;
  std::string hotter;           // "crystal" or "liquid" (or "equal within errors")
};
Coexistence coexistence_temperatures(const ChiBranchModel& fluid, const ChiBranchModel& s1,
                                     const theory::Mixture& mixture, const theory::Restitution& restitution,
                                     const theory::Driving& driving, double phi_liq, double phi_sol);

struct MeasuredPoint {
  std::string branch;
  double phi;
  theory::ContactValues chi;  // measured chi_ij at this point
  double T_S, T_S_err, T_L, T_L_err, T, T_err;
};
struct PointComparison {
  MeasuredPoint measured;
  double T_S_theory, T_L_theory, T_theory;
  double relative_error;  // (T_measured - T_theory) / T_theory
};
// Where each point's chi_ij come from while fitting: nothing (the measured chi of the
// point) or a theory chi model per point, re-evaluated at every trial restitution (the
// S1 model depends on alpha; docs/kinetic-theory.md §4b). Returns chi at (point, restitution).
using ChiProvider = std::function<theory::ContactValues(const MeasuredPoint&, const theory::Restitution&)>;

// The theory at each point's measured chi_ij.
// With `chi`: the theory at the provider's chi (recorded in each comparison's measured.chi).
std::vector<PointComparison> compare_temperatures(const std::vector<MeasuredPoint>& points,
                                                  const theory::Mixture& mixture, const theory::Restitution& restitution,
                                                  const theory::Driving& driving, const ChiProvider& chi = {});

enum class FreeParameter { alpha, gamma, bath_temperature };
FreeParameter parse_free_parameter(const std::string& name);  // alpha | gamma | Tb
std::string to_string(FreeParameter p);

struct FittedValue {
  std::string name;
  double value = 0, error = 0;
};
struct TemperatureFitSummary {
  std::vector<FittedValue> parameters;
  theory::Restitution restitution;
  theory::Driving driving;
  double chi2 = 0, reduced_chi2 = 0;
  int dof = 0;
  double p_value = 1;      // chi2_p_value(chi2, dof)
  double error_scale = 1;  // sqrt(chi2/dof) when > 1: parameter errors are scaled by it
  bool rejected = false;   // p_value < kRejectPValue: the theory does not describe the data
  Termination termination = Termination::failure;  // granmix/core/termination.hpp
  bool ill_conditioned = false;
  std::string warning;
  std::vector<PointComparison> points;  // at the fitted parameters
  bool converged() const { return termination == Termination::converged; }
  std::string BriefReport() const;
};
// Weighted least squares on (T_S, T_L) of every point, the theory at the measured
// chi_ij (or `chi` when given: a table of temperatures alone); starts from `restitution` / `driving`. Derivatives by central
// differences of the steady-state solution (solved to 1e-13, so a relative step
// of 1e-6 is safe). Throws InputError for too few points.
TemperatureFitSummary fit_temperatures(const std::vector<MeasuredPoint>& points, const theory::Mixture& mixture,
                                       const theory::Restitution& restitution, const theory::Driving& driving,
                                       const std::vector<FreeParameter>& free, const ChiProvider& chi = {});

}  // namespace granmix::fitting
