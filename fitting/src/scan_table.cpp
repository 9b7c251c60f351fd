#include "granmix/fitting/scan_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "granmix/theory/errors.hpp"

namespace granmix::fitting {
namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r"), e = field.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
}  // namespace

ScanTable ScanTable::from_rows(std::string source, std::vector<std::string> columns, std::vector<TableRow> rows) {
  ScanTable t;
  t.source_ = std::move(source);
  t.columns_ = std::move(columns);
  t.rows_ = std::move(rows);
  return t;
}

ScanTable ScanTable::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the table");
  ScanTable t;
  t.source_ = path;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    if (t.columns_.empty()) {
      t.columns_ = split(line);
      continue;
    }
    const auto fields = split(line);
    if (fields.size() != t.columns_.size())
      throw InputError(path + ":" + std::to_string(number) + ": expected " + std::to_string(t.columns_.size()) +
                       " fields, found " + std::to_string(fields.size()));
    TableRow row;
    row.line = number;
    for (size_t c = 0; c < fields.size(); ++c) {
      if (t.columns_[c] == "branch") {
        row.branch = fields[c];
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(fields[c].c_str(), &end);
      // Non-numeric text is kept as NaN and reported only if the column is used.
      row.values[t.columns_[c]] = (fields[c].empty() || *end != '\0') ? std::nan("") : v;
    }
    t.rows_.push_back(std::move(row));
  }
  if (t.columns_.empty()) throw InputError(path + ": empty table (no header)");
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
