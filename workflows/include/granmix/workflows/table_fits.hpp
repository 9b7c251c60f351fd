#pragma once
// Fits against a table of measurements (a `granmix scan` table or the user's own,
// docs/fitting.md): the rows of each branch (S1 rows whose crystal melted left out),
// chi_ij(phi) branch fits, measured temperatures, smooth T(phi) curves per branch, and
// the temperatures of two coexisting phases from those curves or, outside their data,
// from the theory's own chi model (never a fitted model extrapolated past its data).
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "granmix/fitting/chi_fit.hpp"
#include "granmix/fitting/profile_fit.hpp"
#include "granmix/fitting/scan_table.hpp"
#include "granmix/fitting/temperature.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/mixture.hpp"

namespace granmix::workflows {

// Column names after NAME=COLUMN renames (for the user's own tables).
class ColumnMap {
 public:
  ColumnMap() = default;
  // Each entry "NAME=COLUMN"; throws ParameterError("map", ...) for a bad one.
  explicit ColumnMap(const std::vector<std::string>& maps);
  std::string operator()(const std::string& name) const;

 private:
  std::map<std::string, std::string> rename_;
};

// An S1 row with F_S1 below this is a crystal that melted during its run: a fluid point
// mislabelled by its start (docs/fitting.md §2). One threshold with the theory's table reader.
using theory::kMeltedFS1;

struct BranchRows {
  std::vector<fitting::TableRow> rows;
  std::vector<double> melted_phi;  // S1 rows left out (F_S1 < kMeltedFS1)
};
// The rows of `branch` ("fluid" or "s1"; every row if the table has no branch column),
// melted S1 rows left out when the table has F_S1.
BranchRows branch_rows(const fitting::ScanTable& table, const std::string& branch, const ColumnMap& columns = {});

// chi_ij with errors from rows; InputError for a chi outside [0, 1e6] (not a contact value).
std::vector<fitting::ChiPoint> chi_points(const fitting::ScanTable& table, const std::vector<fitting::TableRow>& rows,
                                          const ColumnMap& columns = {});
// The measured T_i and chi_ij of the rows of `branch` ("" = every row). Without
// `with_chi` the chi columns are not read (a table of temperatures alone; chi from a model).
std::vector<fitting::MeasuredPoint> measured_points(const fitting::ScanTable& table, const std::string& branch,
                                                    const ColumnMap& columns = {}, bool with_chi = true);

// chi_ij from the theory for each point instead of measured columns: `model` ("lens",
// "jenkins-mancini", "henderson" or "s1-cell"; "default" or "") for the rows of the branch it
// describes, the branch's default model (docs/kinetic-theory.md §4) for the others;
// re-evaluated at each trial restitution (s1-cell depends on alpha). Throws ParameterError for
// an unknown model, and (when called) for a phi outside the model's range.
fitting::ChiProvider theory_chi(const std::string& model, const theory::Mixture& mixture);
// Per point, the caveat (ContactValueModel::caveat) of the model theory_chi(model, ...) uses
// there at restitution r: "" where that model was validated.
std::vector<std::string> theory_chi_caveats(const std::string& model, const theory::Mixture& mixture,
                                            const std::vector<fitting::MeasuredPoint>& points,
                                            const theory::Restitution& r);

struct BranchCurve {
  std::string branch;
  fitting::ChiFitSummary fit;
  double phi_min = 0, phi_max = 0;  // the data the fit saw
  std::vector<fitting::CurvePoint> curve;
  std::vector<double> melted_phi;
};
// Per branch with >= 3 rows (and chi errors in the table): the chi fit and T(phi) on
// `points` evenly spaced phi across its data. `branch` "" = both.
std::vector<BranchCurve> branch_curves(const fitting::ScanTable& table, const std::string& branch,
                                       const ColumnMap& columns, const theory::Mixture& mixture,
                                       const theory::Restitution& restitution, const theory::Driving& driving,
                                       int points);

struct PhaseEstimate {
  double phi = 0, T = 0, T_err = 0, T_S = 0, T_L = 0;
  bool from_fit = false;   // the fitted branch curve (inside its data), else the theory's model
  std::string chi_source;  // which chi and why
  std::string chi_model;   // the theory model's name when !from_fit
  std::string reason;      // why not the fit (no rows of the branch, phi outside its data)
  std::string chi_warning; // the theory model's caveat at phi when !from_fit ("" where validated)
};
struct TableCoexistence {
  PhaseEstimate liquid, crystal;
  double difference = 0, difference_err = 0;  // T_crystal - T_liquid
  std::string hotter;                         // theory::hotter_phase
};
// Throws ParameterError(flag, ...) unless 0 < phi_liq < phi_sol < 1.
TableCoexistence coexistence_from_curves(const std::vector<BranchCurve>& curves, double phi_liq, double phi_sol,
                                         const theory::Mixture& mixture, const theory::Restitution& restitution,
                                         const theory::Driving& driving, const std::string& flag = "coexistence");

// One warning per distinct caveat, its phi range named: "warning: <who> at phi = a .. b (n points):
// <caveat>" (who: "chi model 'NAME'", or "the chi model" for model ""). Empty caveats are skipped.
std::vector<std::string> chi_caveat_warnings(const std::string& model,
                                             const std::vector<std::pair<double, std::string>>& caveats);

// A phi(x) profile from a table with columns x, phi [, phi_err] (after renames), fitted with
// tanh interfaces (fitting::fit_tanh_profile; box_length 0: bins x bin width).
fitting::ProfileFit fit_table_profile(const fitting::ScanTable& table, const ColumnMap& columns = {},
                                      double box_length = 0.0);

// `granmix fit temperature` whole (docs/fitting.md §2): the theory beside every measured row
// (fitting free restitution/driving parameters if asked), smooth T(phi) curves per branch from
// the fitted chi_ij(phi), and the temperatures of two coexisting phases.
struct TemperatureTableOptions {
  std::string branch;              // "" = every row
  std::vector<std::string> free;   // fitted: alpha, gamma, Tb (empty: compare only)
  std::string chi_model;           // "" = the table's chi columns; else a theory model (theory_chi)
  int curve_points = 50;           // points of each branch curve, >= 2
  std::optional<std::array<double, 2>> coexistence;  // phi_liq, phi_sol
  std::string coexistence_profile;  // or: a phi(x) CSV whose tanh fit gives them (not both)
  ColumnMap columns;
  void validate() const;  // throws ParameterError naming the option (its CLI flag)
};
struct TemperatureTableFit {
  std::optional<fitting::TemperatureFitSummary> fit;  // with free parameters
  std::vector<fitting::PointComparison> points;       // the table's rows, in its order
  std::vector<std::string> chi_warnings;              // per point: the theory chi model's caveat ("" validated)
  std::vector<std::optional<std::array<double, 3>>> chi_errors;  // per point, when the table has them
  bool has_curves = false;  // measured chi with errors: curves were attempted
  std::vector<BranchCurve> curves;
  std::optional<fitting::ProfileFit> coexistence_profile_fit;
  std::optional<TableCoexistence> coexistence;
  std::vector<std::string> messages;  // "warning: ..." and "note: ..." lines, in order (stderr, Python warnings)
  bool warned = false;                // a quality warning: the data reject a fit, ill-conditioned, no convergence
};
// The table's own model must have been checked (theory::check_table_model) by the caller.
TemperatureTableFit fit_temperature_table(const fitting::ScanTable& table, const theory::Mixture& mixture,
                                          const theory::Restitution& restitution, const theory::Driving& driving,
                                          const TemperatureTableOptions& options);

}  // namespace granmix::workflows
