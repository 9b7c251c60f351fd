#include "granmix/core/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"

namespace granmix {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    fields.push_back(b == std::string::npos ? "" : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string csv_line(const std::vector<std::string>& fields) {
  std::string out;
  for (size_t k = 0; k < fields.size(); ++k) out += (k ? "," : "") + fields[k];
  return out + "\n";
}

std::optional<double> parse_number(std::string_view text) {
  if (text.empty()) return std::nullopt;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec == std::errc() && ptr == text.data() + text.size()) return v;  // both are correctly rounded
  const std::string copy(text);  // strtod needs a terminated string
  char* end = nullptr;
  v = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size()) return std::nullopt;
  return v;
}

CsvTable CsvTable::read(const std::string& path, const std::string& what) {
  return parse(read_file(path, what), path, what);
}

CsvTable CsvTable::parse(const std::string& text, const std::string& source, const std::string& what) {
  CsvTable t;
  t.source_ = source;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const bool blank = line.find_first_not_of(" \t\r") == std::string::npos;
    if (blank) continue;
    if (line[0] == '#') {
      if (t.columns_.empty()) t.preamble_.push_back({number, line});
      continue;
    }
    auto fields = split_csv_line(line);
    if (t.columns_.empty()) {
      t.columns_ = std::move(fields);
      t.header_line_ = number;
      continue;
    }
    if (fields.size() != t.columns_.size())
      throw InputError(source + ":" + std::to_string(number) + ": expected " + std::to_string(t.columns_.size()) +
                       " fields, found " + std::to_string(fields.size()));
    t.rows_.push_back({number, std::move(fields)});
  }
  if (t.columns_.empty()) throw InputError(source + ": empty " + what + " (no CSV header)");
  return t;
}

std::optional<size_t> CsvTable::column(const std::string& name) const {
  const auto it = std::find(columns_.begin(), columns_.end(), name);
  if (it == columns_.end()) return std::nullopt;
  return static_cast<size_t>(it - columns_.begin());
}

std::string CsvTable::where(const CsvRow& row, size_t column) const {
  return source_ + ":" + std::to_string(row.line) + ": column '" + columns_.at(column) + "'";
}

double CsvTable::number(const CsvRow& row, size_t column) const {
  const std::string& text = row.fields.at(column);
  const auto v = parse_number(text);
  if (!v || !std::isfinite(*v)) throw InputError(where(row, column) + " holds '" + text + "', not a finite number");
  return *v;
}

}  // namespace granmix
