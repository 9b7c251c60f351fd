#include "granmix/theory/transient.hpp"

#include <cvode/cvode.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "bracketed_root.hpp"
#include "granmix/core/errors.hpp"

namespace granmix::theory {

void TransientOptions::validate() const {
  require_parameter(relative_tolerance > 0.0 && relative_tolerance < 1.0, "relative_tolerance", relative_tolerance, "(0, 1)");
  require_parameter(absolute_tolerance > 0.0 && absolute_tolerance < 1.0, "absolute_tolerance", absolute_tolerance, "(0, 1)");
  if (max_steps < 1) throw ParameterError("max_steps", std::to_string(max_steps), "[1, inf)");
}

bool TransientOptions::IsValid(std::string* error) const { return is_valid(*this, error); }

namespace {

int cvode_rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user_data) {
  const auto* balance = static_cast<const EnergyBalance*>(user_data);
  const sunrealtype* T = N_VGetArrayPointer(y);
  if (!(T[0] > 0.0 && T[1] > 0.0)) return 1;  // recoverable: CVODE retries with a smaller step
  const Temperatures F = balance->time_derivative({T[0], T[1]});
  N_VGetArrayPointer(ydot)[0] = F[0];
  N_VGetArrayPointer(ydot)[1] = F[1];
  return 0;
}

int cvode_jac(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* user_data, N_Vector, N_Vector, N_Vector) {
  const auto* balance = static_cast<const EnergyBalance*>(user_data);
  const sunrealtype* T = N_VGetArrayPointer(y);
  if (!(T[0] > 0.0 && T[1] > 0.0)) return 1;
  const Jacobian2 JF = balance->jacobian({T[0], T[1]});
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) SM_ELEMENT_D(J, i, k) = JF[i][k];
  return 0;
}

// RAII holder of the CVODE objects.
struct Cvode {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix J = nullptr;
  SUNLinearSolver ls = nullptr;
  void* mem = nullptr;
  ~Cvode() {
    if (mem) CVodeFree(&mem);
    if (ls) SUNLinSolFree(ls);
    if (J) SUNMatDestroy(J);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

}  // namespace

TemperatureHistory integrate_temperatures(const EnergyBalance& balance, const Temperatures& initial,
                                          const std::vector<double>& output_times,
                                          const TransientOptions& options) {
  options.validate();
  for (int i = 0; i < kSpecies; ++i)
    if (!(initial[i] > 0.0) || !std::isfinite(initial[i]))
      throw ParameterError(i == kSmall ? "T_S(0)" : "T_L(0)", initial[i], "(0, inf)");
  for (size_t k = 0; k < output_times.size(); ++k) {
    if (!(output_times[k] >= 0.0) || !std::isfinite(output_times[k]))
      throw ParameterError("time", output_times[k], "[0, inf)");
    if (k > 0 && output_times[k] < output_times[k - 1])
      throw ParameterError("time", output_times[k],
                           "[" + format_number(output_times[k - 1]) + ", inf): the output times must not decrease (time " +
                               std::to_string(k) + " follows " + format_number(output_times[k - 1]) + ")");
  }

  TemperatureHistory history;
  Cvode cv;
  if (SUNContext_Create(nullptr, &cv.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  cv.y = N_VNew_Serial(2, cv.ctx);
  N_VGetArrayPointer(cv.y)[0] = initial[0];
  N_VGetArrayPointer(cv.y)[1] = initial[1];
  cv.mem = CVodeCreate(CV_BDF, cv.ctx);
  cv.J = SUNDenseMatrix(2, 2, cv.ctx);
  cv.ls = SUNLinSol_Dense(cv.y, cv.J, cv.ctx);
  if (!cv.y || !cv.mem || !cv.J || !cv.ls) throw std::runtime_error("CVODE allocation failed");
  const double scale = std::max({initial[0], initial[1], balance.driving().bath_temperature});
  CVodeInit(cv.mem, &cvode_rhs, 0.0, cv.y);
  CVodeSStolerances(cv.mem, options.relative_tolerance, options.absolute_tolerance * scale);
  CVodeSetUserData(cv.mem, const_cast<EnergyBalance*>(&balance));
  CVodeSetLinearSolver(cv.mem, cv.ls, cv.J);
  CVodeSetJacFn(cv.mem, &cvode_jac);
  CVodeSetMaxNumSteps(cv.mem, options.max_steps);
  CVodeSetErrHandlerFn(cv.mem, [](int, const char*, const char*, char*, void*) {}, nullptr);

  double t = 0.0;
  for (double tout : output_times) {
    if (tout > t) {
      const int flag = CVode(cv.mem, tout, cv.y, &t, CV_NORMAL);
      if (flag < 0) {
        char* name = CVodeGetReturnFlagName(flag);
        history.message = std::string("CVODE failed before t = ") + format_number(tout) + ": " + (name ? name : "?");
        std::free(name);
        CVodeGetNumSteps(cv.mem, &history.steps);
        return history;
      }
    }
    history.times.push_back(tout);
    const sunrealtype* T = N_VGetArrayPointer(cv.y);
    history.temperatures.push_back({T[0], T[1]});
  }
  CVodeGetNumSteps(cv.mem, &history.steps);
  history.success = true;
  history.message = "integrated to t = " + format_number(output_times.empty() ? 0.0 : output_times.back());
  return history;
}

namespace {
struct CoolingRootData {
  const EnergyBalance* balance;
};
// h(ln r) = zeta_S - zeta_L at T_L = 1, T_S = r (Eq. 23).
double cooling_mismatch(double log_ratio, void* params) {
  const auto* d = static_cast<const CoolingRootData*>(params);
  const double r = std::exp(log_ratio);
  const Temperatures T{r, 1.0};
  return d->balance->collisional_loss_rate(kSmall, T) / r - d->balance->collisional_loss_rate(kLarge, T);
}
}  // namespace

CoolingState homogeneous_cooling_state(const EnergyBalance& balance) {
  CoolingState state;
  const bool coupled = balance.contact_values().LS > 0.0 && balance.number_density(kSmall) > 0.0 &&
                       balance.number_density(kLarge) > 0.0;
  if (!coupled) {
    // Uncoupled species cool independently; no common ratio exists unless
    // one is absent, in which case the tracer ratio still follows Eq. (23).
    if (balance.number_density(kSmall) > 0.0 && balance.number_density(kLarge) > 0.0)
      throw NoSolution("chi_LS = 0: the two species cool independently, no common temperature ratio");
  }
  CoolingRootData data{&balance};
  gsl_function F{&cooling_mismatch, &data};
  double lo = -1.0, hi = 1.0;
  for (int k = 0; k < 60 && cooling_mismatch(lo, &data) > 0.0; ++k) lo *= 2.0;
  for (int k = 0; k < 60 && cooling_mismatch(hi, &data) < 0.0; ++k) hi *= 2.0;
  if (!(cooling_mismatch(lo, &data) <= 0.0 && cooling_mismatch(hi, &data) >= 0.0))
    throw NoSolution("homogeneous cooling state: cannot bracket the temperature ratio");
  const double root = detail::bracketed_root(F, lo, hi);
  state.temperature_ratio = std::exp(root);
  state.cooling_coefficient = balance.collisional_loss_rate(kLarge, {state.temperature_ratio, 1.0});
  return state;
}

double haff_temperature(double T0, double zeta0, double t) {
  if (!(T0 >= 0.0) || !std::isfinite(T0)) throw ParameterError("T0", T0, "[0, inf): the initial temperature");
  if (!(zeta0 >= 0.0) || !std::isfinite(zeta0))
    throw ParameterError("zeta0", zeta0, "[0, inf): the initial cooling rate zeta(T0) = cooling_coefficient sqrt(T0)");
  if (!(t >= 0.0) || !std::isfinite(t)) throw ParameterError("t", t, "[0, inf): the time since T0");
  const double d = 1.0 + 0.5 * zeta0 * t;
  return T0 / (d * d);
}

}  // namespace granmix::theory
