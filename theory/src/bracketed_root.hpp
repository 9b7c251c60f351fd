#pragma once
// The one bracketed root search of the theory (GSL Brent to 1e-15): the cooling states'
// temperature ratio, Maxwellian (Eq. 23) and Sonine (Eq. 37), both on ln(T_S/T_L).
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

namespace granmix::theory::detail {

// Root of F in [lo, hi] (F(lo) <= 0 <= F(hi), checked by the caller).
inline double bracketed_root(gsl_function F, double lo, double hi) {
  gsl_set_error_handler_off();
  gsl_root_fsolver* solver = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(solver, &F, lo, hi);
  double root = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    gsl_root_fsolver_iterate(solver);
    root = gsl_root_fsolver_root(solver);
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(solver), gsl_root_fsolver_x_upper(solver), 1e-15, 1e-15) ==
        GSL_SUCCESS)
      break;
  }
  gsl_root_fsolver_free(solver);
  return root;
}

}  // namespace granmix::theory::detail
