#pragma once
// Ceres' TerminationType in granmix's vocabulary (granmix/core/termination.hpp): a fit
// has converged only when Ceres says CONVERGENCE and its solution is usable.
#include <ceres/ceres.h>

#include "granmix/core/termination.hpp"

namespace granmix::fitting::detail {

inline Termination termination_of(const ceres::Solver::Summary& summary) {
  if (summary.termination_type == ceres::CONVERGENCE && summary.IsSolutionUsable()) return Termination::converged;
  if (summary.termination_type == ceres::NO_CONVERGENCE) return Termination::no_convergence;
  return Termination::failure;
}

}  // namespace granmix::fitting::detail
