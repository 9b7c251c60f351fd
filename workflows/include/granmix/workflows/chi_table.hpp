#pragma once
// The chi-table format granmix writes (docs/fitting.md §0): one row per run, the
// columns of chi_table_columns(). Version 2: chi_ij = collision route, chi_ij_contact =
// contact route. A granmix table's first line "# granmix-chi-table 2 {provenance}"
// carries the run's model.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "granmix/sim/sampler.hpp"
#include "granmix/theory/contact_values.hpp"

namespace granmix::workflows {

inline constexpr int kChiTableFormatVersion = 2;

// branch, phi, then every measured value with its _err.
const std::vector<std::string>& chi_table_columns();
std::string chi_table_header();  // the columns joined, with '\n'
// One row (with '\n'): phi to 12 digits (the box area carries round-off in the last ones).
std::string chi_table_row(const std::string& branch, const sim::SampleResult& result);
// Whether a row says its --target-error run ended at --max-time before its targets.
bool chi_table_row_missed_target(const std::string& row);
// The phi of an s1 row whose crystal melted during its run (F_S1 < theory::kMeltedFS1), else nullopt.
std::optional<double> chi_table_row_melted_s1(const std::string& row);

// The model line of a table: "# granmix-chi-table <version> <provenance JSON>\n".
std::string chi_table_preamble(const nlohmann::json& provenance);
// The provenance parameters of a granmix chi table; nullopt for a table without that line (a
// user's own table). Throws InputError for a granmix table of another format version or one
// written before the format carried its model.
std::optional<nlohmann::json> read_chi_table_provenance(const std::string& path);
// The mixture, restitution and driving of that line (theory::check_chi_origin compares them with
// a use); nullopt for a user's own table. Throws InputError for a model line that lacks one.
std::optional<theory::ChiTableOrigin> chi_table_origin(const std::string& path);

// A scan's chi table (`granmix scan --out`, Python's chi_table): the model line of `provenance`
// (omitted when it is null), the header and every row given, with what the rows say that the
// user must hear: S1 starts that melted (F_S1 < theory::kMeltedFS1) and targets missed at the
// production limit.
struct ScanChiTable {
  std::string text;
  std::size_t rows = 0, missed_targets = 0;
  std::vector<double> melted_s1;   // phi of the melted S1 rows
  std::vector<std::string> notes;  // "note: ..." / "warning: ..." lines for the above
};
ScanChiTable scan_chi_table(const nlohmann::json& provenance, const std::vector<std::string>& rows);

}  // namespace granmix::workflows
