#include "granmix/fitting/scan_table.hpp"

#include <algorithm>
#include <cmath>

#include "granmix/core/csv.hpp"
#include "granmix/core/errors.hpp"

namespace granmix::fitting {

ScanTable ScanTable::from_rows(std::string source, std::vector<std::string> columns, std::vector<TableRow> rows) {
  ScanTable t;
  t.source_ = std::move(source);
  t.columns_ = std::move(columns);
  t.rows_ = std::move(rows);
  return t;
}

ScanTable ScanTable::read(const std::string& path) {
  const CsvTable csv = CsvTable::read(path, "table");
  ScanTable t;
  t.source_ = path;
  t.columns_ = csv.columns();
  for (const CsvRow& r : csv.rows()) {
    TableRow row;
    row.line = r.line;
    for (size_t c = 0; c < r.fields.size(); ++c) {
      if (t.columns_[c] == "branch") {
        row.branch = r.fields[c];
        continue;
      }
      // Non-numeric text is kept as NaN and reported only if the column is used.
      row.values[t.columns_[c]] = parse_number(r.fields[c]).value_or(std::nan(""));
    }
    t.rows_.push_back(std::move(row));
  }
  return t;
}

bool ScanTable::has_column(const std::string& column) const {
  return std::find(columns_.begin(), columns_.end(), column) != columns_.end();
}

void ScanTable::require_columns(const std::vector<std::string>& columns) const {
  for (const auto& c : columns)
    if (!has_column(c)) throw InputError(source_ + ": missing column '" + c + "'");
}

std::vector<TableRow> ScanTable::rows(const std::string& branch) const {
  if (branch.empty() || !has_column("branch")) return rows_;
  std::vector<TableRow> out;
  for (const auto& r : rows_)
    if (r.branch == branch) out.push_back(r);
  return out;
}

double ScanTable::value(const TableRow& row, const std::string& column, bool allow_zero_error) const {
  const auto it = row.values.find(column);
  if (it == row.values.end()) throw InputError(source_ + ": missing column '" + column + "'");
  const double v = it->second;
  const std::string where = source_ + ":" + std::to_string(row.line) + ": column '" + column + "'";
  if (!std::isfinite(v)) throw InputError(where + " is not a finite number");
  const bool is_error = column.size() > 4 && column.compare(column.size() - 4, 4, "_err") == 0;
  if (is_error && v < 0) throw InputError(where + " = " + format_number(v) + " is a negative error (allowed > 0)");
  if (is_error && v == 0 && !allow_zero_error)
    throw InputError(where + " = 0: a zero error cannot weight a fit (allowed > 0)");
  return v;
}

}  // namespace granmix::fitting
