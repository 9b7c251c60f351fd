#pragma once
// The one CSV dialect granmix reads and writes (docs/fitting.md §0): comma-separated,
// a header line naming the columns, '#' lines are comments (a granmix table's first
// line carries its provenance), blank lines skipped, spaces around fields trimmed.
// No quoting: no granmix column holds a comma.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace granmix {

struct CsvRow {
  int line = 0;                     // line in the file (1-based), for messages
  std::vector<std::string> fields;  // as many as the header has columns
};

struct CsvComment {
  int line = 0;
  std::string text;  // the whole line, '#' included
};

class CsvTable {
 public:
  // Reads `path`; `what` names the file's role in messages ("chi table"). Throws
  // InputError naming file and line for a missing file, no header, or a row whose
  // field count differs from the header's.
  static CsvTable read(const std::string& path, const std::string& what = "table");
  // The same from text already in memory; `source` names it in messages.
  static CsvTable parse(const std::string& text, const std::string& source, const std::string& what = "table");

  const std::string& source() const { return source_; }
  const std::vector<std::string>& columns() const { return columns_; }
  int header_line() const { return header_line_; }
  const std::vector<CsvRow>& rows() const { return rows_; }
  // Comment lines before the header (a granmix table's provenance line is the first).
  const std::vector<CsvComment>& preamble() const { return preamble_; }
  std::optional<size_t> column(const std::string& name) const;

  // The field as a finite number, or InputError "file:line: column 'name' holds 'text', not a finite number".
  double number(const CsvRow& row, size_t column) const;
  // "file:line: column 'name'" for messages about one field.
  std::string where(const CsvRow& row, size_t column) const;

 private:
  std::string source_;
  std::vector<std::string> columns_;
  int header_line_ = 0;
  std::vector<CsvRow> rows_;
  std::vector<CsvComment> preamble_;
};

// Splits one line at commas, trimming spaces, tabs and a trailing CR of each field.
std::vector<std::string> split_csv_line(const std::string& line);
// Joins fields with commas and ends the line with '\n'.
std::string csv_line(const std::vector<std::string>& fields);
// Parses a whole field as a double (strtod's grammar, nothing left over); nullopt if it is not
// one. std::from_chars first (several times faster: trajectory readers parse millions of
// fields), strtod for whatever it does not take whole (leading spaces or '+', hex, out of range).
std::optional<double> parse_number(std::string_view text);

}  // namespace granmix
