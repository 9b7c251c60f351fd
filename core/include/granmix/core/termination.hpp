#pragma once
// How an iterative computation ended, one vocabulary for every Summary (after Ceres'
// TerminationType): the steady-state and Sonine solvers, the fits, a targeted sampler
// run. `converged` is the only outcome whose numbers answer the question asked.
#include <string>

namespace granmix {

enum class Termination {
  converged,       // the tolerance (or every target error) was met
  no_convergence,  // an iteration or time limit was reached first; the last iterate is reported
  failure,         // a numerical failure (non-finite residual, failed line search, singular step)
};

// "converged", "no_convergence", "failure": the spelling of the JSON files and Python.
std::string to_string(Termination termination);
// "CONVERGED", "NO CONVERGENCE", "FAILED": the first word of every BriefReport() outcome.
const char* report_word(Termination termination);

}  // namespace granmix
