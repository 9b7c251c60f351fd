#pragma once
// The model of docs/kinetic-theory.md §1 as the theory sees it: the mixture,
// restitution and driving of granmix::core (one definition, one validation, shared
// with the sampler), plus the contact values chi_ij the theory consumes.
#include "granmix/core/model.hpp"

namespace granmix::theory {

using granmix::ContactRule;
using granmix::Driving;
using granmix::DrivingModel;
using granmix::kLarge;
using granmix::kSmall;
using granmix::kSpecies;
using granmix::Mixture;
using granmix::Restitution;
using granmix::S1ClosePacking;
using granmix::s1_close_packing;
using granmix::to_string;

// Contact values chi_ij of the pair distribution function; each >= 0.
struct ContactValues {
  double SS = 1.0, LS = 1.0, LL = 1.0;
  double operator()(int i, int j) const {
    return (i == kSmall && j == kSmall) ? SS : (i == kLarge && j == kLarge) ? LL : LS;
  }
  void validate() const;
};

}  // namespace granmix::theory
