#pragma once
// The error categories of every granmix library, the CLI's exit codes and Python's
// exception classes (ARCHITECTURE.md, "Errors"):
//   ParameterError  a bad input value              exit 2, Python ValueError
//   InputError      a malformed input file         exit 2, Python ValueError
//   NoSolution      a solver / run reached nothing exit 3, Python RuntimeError
//   FileError       an output could not be written exit 1, Python OSError
#include <stdexcept>
#include <string>

namespace granmix {

// A bad input value. `parameter()` is the name used on the command line
// (without the leading dashes), so the CLI and the Python bindings can report
// the same message: "<parameter> = <value> is outside the allowed range <range>".
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string parameter, const std::string& value, std::string allowed);
  ParameterError(std::string parameter, double value, std::string allowed);
  const std::string& parameter() const noexcept { return parameter_; }
  const std::string& value() const noexcept { return value_; }
  const std::string& allowed() const noexcept { return allowed_; }

 private:
  std::string parameter_;
  std::string value_;
  std::string allowed_;
};

// A malformed input file (a chi table, say): names the file, line and column.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A solver, integrator or run that did not reach a result (no steady state, no
// convergence, a collapse): the exit-3 category.
class NoSolution : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An output that could not be written (disk full, permissions): names the file and errno.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Formats a double with enough digits to round-trip (%.17g) but no trailing noise.
std::string format_number(double value);

// The one range check: throws ParameterError(parameter, value, allowed) unless `value`
// is finite and `in_range` holds. `allowed` is the range as the user reads it, e.g. "(0, 1]".
void require_parameter(bool in_range, const std::string& parameter, double value, const std::string& allowed);

// Ceres-style `IsValid(std::string*)` for any options type with a `validate()` that throws
// ParameterError: false and the message instead of the exception.
template <class Options>
bool is_valid(const Options& options, std::string* error) {
  try {
    options.validate();
    return true;
  } catch (const ParameterError& e) {
    if (error) *error = e.what();
    return false;
  }
}

}  // namespace granmix
