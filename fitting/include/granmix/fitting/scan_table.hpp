#pragma once
// A CSV table with named columns (a `granmix scan` table or the user's own
// simulation output): every value checked on read, errors name column and row.
#include <map>
#include <string>
#include <vector>

namespace granmix::fitting {

struct TableRow {
  int line = 0;                         // line in the file (1-based), for messages
  std::string branch;                   // "" if the table has no branch column
  std::map<std::string, double> values; // every numeric column
};

class ScanTable {
 public:
  // Reads the CSV; '#' lines are comments. Throws granmix::InputError (file:line: column ...).
  static ScanTable read(const std::string& path);
  static ScanTable from_rows(std::string source, std::vector<std::string> columns, std::vector<TableRow> rows);

  // Throws InputError naming the first missing column.
  void require_columns(const std::vector<std::string>& columns) const;
  // Rows of one branch (all rows when branch is empty or the table has no branch column).
  std::vector<TableRow> rows(const std::string& branch = "") const;
  // Value of `column` in `row`: finite, and > 0 for columns ending in "_err"
  // (== 0 allowed where allow_zero_error). Throws InputError naming column and row.
  double value(const TableRow& row, const std::string& column, bool allow_zero_error = false) const;
  bool has_column(const std::string& column) const;
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> columns_;
  std::vector<TableRow> rows_;
};

}  // namespace granmix::fitting
