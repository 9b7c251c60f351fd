#pragma once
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
  const std::string& allowed() const noexcept { return allowed_; }

 private:
  std::string parameter_;
  std::string allowed_;
};

// A malformed input file (a chi table, say): names the file, line and column.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Formats a double with enough digits to round-trip (%.17g) but no trailing noise.
std::string format_number(double value);

}  // namespace granmix
