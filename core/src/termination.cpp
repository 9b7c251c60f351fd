#include "granmix/core/termination.hpp"

namespace granmix {

std::string to_string(Termination termination) {
  switch (termination) {
    case Termination::converged: return "converged";
    case Termination::no_convergence: return "no_convergence";
    case Termination::failure: return "failure";
  }
  return "failure";
}

const char* report_word(Termination termination) {
  switch (termination) {
    case Termination::converged: return "CONVERGED";
    case Termination::no_convergence: return "NO CONVERGENCE";
    case Termination::failure: return "FAILED";
  }
  return "FAILED";
}

}  // namespace granmix
