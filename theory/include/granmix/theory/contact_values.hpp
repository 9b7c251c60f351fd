#pragma once
// Models of the contact values chi_ij(phi) of the pair distribution function
// (docs/kinetic-theory.md §5). Each model states the phi range it is valid on.
#include <memory>
#include <string>
#include <vector>

#include "granmix/theory/mixture.hpp"

namespace granmix::theory {

class ContactValueModel {
 public:
  virtual ~ContactValueModel() = default;
  virtual std::string name() const = 0;
  // Largest area fraction (exclusive) at which the model may be evaluated.
  virtual double max_area_fraction(const Mixture& mixture) const = 0;
  // Smallest area fraction (exclusive unless a table says otherwise).
  virtual double min_area_fraction(const Mixture&) const { return 0.0; }
  // chi_ij at phi. Throws ParameterError("phi", ...) outside the valid range.
  ContactValues evaluate(const Mixture& mixture, double area_fraction) const;

 protected:
  virtual ContactValues evaluate_unchecked(const Mixture& mixture, double area_fraction) const = 0;
  virtual bool includes_min() const { return false; }
};

// Values given by the user, the same at every phi (Eq. 18).
std::unique_ptr<ContactValueModel> make_constant_chi(const ContactValues& values);

// Henderson (1975) one-component hard-disk contact value, used for every pair
// at the total phi: chi = (1 - 7 phi / 16) / (1 - phi)^2 (Eq. 19).
std::unique_ptr<ContactValueModel> make_henderson_chi();

// Jenkins & Mancini (1987) additive binary disk mixture, identical to the
// Santos-Yuste-Lopez de Haro (1999) construction built on Henderson's
// one-component value (Eq. 20). For a non-additive mixture the additive
// sigma_ij enter the formula (an approximation, stated in the output).
std::unique_ptr<ContactValueModel> make_jenkins_mancini_chi();

// Measured chi_ij(phi) interpolated in phi (monotone Steffen splines from GSL
// for >= 3 points, linear for 2; Eq. 21). Valid on [phi_min, phi_max] of the table
// (a one-row table, e.g. from one `granmix sample`, is valid at its phi only).
struct ChiTableRow {
  double phi, SS, LS, LL;
};
std::unique_ptr<ContactValueModel> make_table_chi(std::vector<ChiTableRow> rows, std::string source = "table");
// The phi values of a table model's rows (empty for other models).
std::vector<double> table_area_fractions(const ContactValueModel& model);

// Reads a CSV table with a header naming at least the columns phi, chi_SS,
// chi_LS, chi_LL (any order; other columns ignored, e.g. the `_err` columns a
// scan writes). If a `branch` column exists, only rows whose branch equals
// `branch` are kept; `branch` must be given when the table holds several.
// Throws InputError naming the file, line and column.
std::vector<ChiTableRow> read_chi_table(const std::string& path, const std::string& branch = "");

// "henderson" | "jenkins-mancini" (alias "jm", "syl"). Throws ParameterError("chi-model", ...).
std::unique_ptr<ContactValueModel> make_chi_model(const std::string& name);

}  // namespace granmix::theory
