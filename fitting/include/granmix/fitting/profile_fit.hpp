#pragma once
// Coexistence densities from a direct-coexistence profile phi(x) (docs/fitting.md §6):
// a crystal slab between two tanh interfaces in a periodic box,
//   phi(x) = phi_liq + (phi_sol - phi_liq)/2 [tanh((x - x1)/w) - tanh((x - x2)/w)]   (Eq. F6).
#include <string>
#include <vector>

#include "granmix/core/termination.hpp"

namespace granmix::fitting {

struct ProfileFit {
  double phi_liq = 0, phi_liq_err = 0;
  double phi_sol = 0, phi_sol_err = 0;
  double x1 = 0, x2 = 0, width = 0, width_err = 0;  // interfaces in the input's x (mod box length)
  double reduced_chi2 = 0;
  bool weighted = false;  // false: no errors given, covariance scaled by chi2/dof
  Termination termination = Termination::failure;  // granmix/core/termination.hpp
  // The interface width is not determined by the data (width_err >= width: e.g. the
  // interfaces are sharper than a bin, or there is no interface); `warning` says so.
  bool width_undetermined = false;
  bool rejected = false;  // weighted fit with p(chi2) < 1e-3 (docs/fitting.md §2)
  std::string warning;
  bool converged() const { return termination == Termination::converged; }
  std::string BriefReport() const;
};

// x: bin centres (increasing, equally spaced over one box length); phi_err may be
// empty. Throws InputError for too few bins or no visible slab.
ProfileFit fit_tanh_profile(const std::vector<double>& x, const std::vector<double>& phi,
                            const std::vector<double>& phi_err, double box_length = 0.0);

}  // namespace granmix::fitting
