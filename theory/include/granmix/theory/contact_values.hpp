#pragma once
// Models of the contact values chi_ij(phi) of the pair distribution function
// (docs/kinetic-theory.md §5). Each model states the phi range it is valid on.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "granmix/theory/mixture.hpp"

namespace granmix::theory {

// The model a measured chi table was made with (a granmix table's model line, docs/fitting.md
// §1): its chi_ij belong to that mixture, restitution and driving, and to no other.
struct ChiTableOrigin {
  std::string table;  // the file, for messages
  Mixture mixture;
  Restitution restitution;
  Driving driving;
};

class ContactValueModel {
 public:
  virtual ~ContactValueModel() = default;
  virtual std::string name() const = 0;
  // Largest area fraction (exclusive) at which the model may be evaluated.
  virtual double max_area_fraction(const Mixture& mixture) const = 0;
  // Smallest area fraction (exclusive unless a table says otherwise).
  virtual double min_area_fraction(const Mixture&) const { return 0.0; }
  // chi_ij at phi. Throws ParameterError("phi", ...) outside the valid range
  // (and ParameterError for a mixture the model does not describe).
  ContactValues evaluate(const Mixture& mixture, double area_fraction) const;
  // What the model is and where it has been checked, for the output's provenance.
  virtual std::string validity() const { return ""; }
  // Throws ParameterError if the model does not describe this mixture.
  virtual void check_mixture(const Mixture&) const {}
  // Why chi_ij at (mixture, phi) is less certain than validity() states: "" where the model was
  // validated (inside its evaluable range), else what lies outside (phi beyond the checked
  // range, a mixture unlike the checked ones) and how far off it was found. The callers say it
  // loudly (granmix predict: stderr and chi_warning; Python: PredictedPoint.chi_warning).
  virtual std::string caveat(const Mixture&, double) const { return ""; }
  // The model of the run that measured these values (tables read with their model line), else null.
  virtual const ChiTableOrigin* origin() const { return nullptr; }

 protected:
  virtual ContactValues evaluate_unchecked(const Mixture& mixture, double area_fraction) const = 0;
  virtual bool includes_min() const { return false; }
  virtual bool includes_max() const { return includes_min(); }
  // How far outside [min, max] a phi may lie and still count as inside (tables: the
  // phi a run printed and the phi its table row holds differ in the last digits).
  virtual double range_tolerance() const { return 0.0; }
};

// The phase whose contact values a model describes.
enum class Phase { fluid, s1 };
std::string to_string(Phase phase);
Phase parse_phase(const std::string& name);  // "fluid" | "s1"; throws ParameterError("branch", ...)

// Exact first-order coefficients c_ij of chi_ij = 1 + c_ij phi + O(phi^2) for any
// sigma_LS (lens areas of the exclusion disks, docs/kinetic-theory.md Eq. 26).
ContactValues first_order_chi_coefficients(const Mixture& mixture);

// Exact second-order coefficients d_ij of chi_ij = 1 + c_ij phi + d_ij phi^2 + O(phi^3)
// (the eight two-field-point diagrams of the cavity function, Eq. 28; deterministic
// quadrature, ~0.1 s per mixture). For one-component disks d = 4 B4/B2^3 = 2.12892.
ContactValues second_order_chi_coefficients(const Mixture& mixture);

// Area of the intersection of two disks of radii a, b whose centres are d apart (Eq. 26).
double lens_area(double a, double b, double d);

// Close packing of the S1 crystal: granmix::s1_close_packing (core/model.hpp, Eq. 29).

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
std::unique_ptr<ContactValueModel> make_table_chi(std::vector<ChiTableRow> rows, std::string source = "table",
                                                  std::optional<ChiTableOrigin> origin = std::nullopt);
// A table made with another model than the one it is used with gives the wrong temperatures with
// no sign of it: throws InputError naming the first quantity (q, x_S, sigma_LS, m_S/m_L, alpha_ij,
// the driving, T_b, gamma, Delta) whose value differs (relative 1e-9) between `model`'s origin and
// (mixture, restitution, driving), and both values. Quantities named in `free` (alpha, gamma, Tb:
// fitted) are not compared. Models without an origin pass.
void check_chi_origin(const ContactValueModel& model, const Mixture& mixture, const Restitution& restitution,
                      const Driving& driving, const std::vector<std::string>& free = {});
// The same for a table's origin itself (a table used by its rows, not as a chi model).
void check_table_model(const ChiTableOrigin& origin, const Mixture& mixture, const Restitution& restitution,
                       const Driving& driving, const std::vector<std::string>& free = {});
// The branch of a chi table to read for `phis`: "" for a table of one branch (or none named); for a
// table of both (scan --branch auto) the one whose rows span every phi; neither or both is a
// ParameterError("branch", ...) naming each branch's range.
std::string chi_table_branch_for(const std::string& path, const std::vector<double>& phis);
// The phi values of a table model's rows (empty for other models).
std::vector<double> table_area_fractions(const ContactValueModel& model);

// Reads a CSV table with a header naming at least the columns phi, chi_SS,
// chi_LS, chi_LL (any order; other columns ignored, e.g. the `_err` columns a
// scan writes). If a `branch` column exists, only rows whose branch equals
// `branch` are kept; `branch` must be given when the table holds several. S1 rows whose
// crystal melted during their run (an F_S1 column below kMeltedFS1: fluid points labelled by
// their start) are left out, their phi appended to *melted; an S1 branch with no crystal left
// is an InputError. Throws InputError naming the file, line and column.
std::vector<ChiTableRow> read_chi_table(const std::string& path, const std::string& branch = "",
                                        std::vector<double>* melted = nullptr);

// An S1 row with F_S1 below this is a crystal that melted during its run (docs/fitting.md §2).
inline constexpr double kMeltedFS1 = 0.5;
// "s1 rows at phi = a, b have F_S1 < 0.5 (the crystal melted)": the one wording of the notes
// (CLI, Python) about melted S1 rows left out; callers add what they were left out of.
std::string melted_s1_note(const std::vector<double>& phis);

// Fluid contact values of non-additive (and additive) binary disks, exact to first
// order in phi (Eq. 26), higher orders by Eq. (27); validated against the sampler's
// alpha = 1 reference table (tests/data/reference_chi) for phi <= 0.82. The default
// fluid model.
std::unique_ptr<ContactValueModel> make_lens_fluid_chi();

// S1 crystal (x_S = 0.5): chi_SS = 0, chi_LS and chi_LL from the bond free-volume
// (cell) theory of Eq. (30), diverging at the S1 close packing, with the fitted
// prefactor of Eq. (31) and its inelastic factor (alpha_LS, alpha_LL of
// `restitution`). The default S1 model.
std::unique_ptr<ContactValueModel> make_s1_cell_chi(const Restitution& restitution = Restitution::uniform(1.0));

// The default model of a phase: S1 -> s1-cell; fluid -> jenkins-mancini for an
// additive mixture, lens otherwise (docs/kinetic-theory.md §4).
std::unique_ptr<ContactValueModel> make_default_chi(Phase phase, const Mixture& mixture,
                                                    const Restitution& restitution = Restitution::uniform(1.0));

// "lens" | "henderson" | "jenkins-mancini" (alias "jm", "syl") | "s1-cell" (with
// `restitution`). Throws ParameterError("chi-model", ...).
std::unique_ptr<ContactValueModel> make_chi_model(const std::string& name,
                                                  const Restitution& restitution = Restitution::uniform(1.0));

}  // namespace granmix::theory
