#pragma once
// The chi-table format granmix writes (docs/fitting.md §0): one row per run, the
// columns of chi_table_columns(). Version 2: chi_ij = collision route, chi_ij_contact =
// contact route. A granmix table's first line "# granmix-chi-table 2 {provenance}"
// carries the run's model (written by the CLI, which owns the JSON).
#include <optional>
#include <string>
#include <vector>

#include "granmix/sim/sampler.hpp"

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

}  // namespace granmix::workflows
