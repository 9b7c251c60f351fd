#include "granmix/workflows/chi_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <sstream>
#include <vector>

#include "granmix/theory/contact_values.hpp"

#include "granmix/core/csv.hpp"

namespace granmix::workflows {

const std::vector<std::string>& chi_table_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c{"branch", "phi"};
    for (const char* key : {"T_S", "T_L", "T", "chi_SS", "chi_LS", "chi_LL", "chi_SS_contact", "chi_LS_contact",
                            "chi_LL_contact", "Z", "q4", "q6", "psi6", "F_S1"}) {
      c.emplace_back(key);
      c.push_back(std::string(key) + "_err");
    }
    // The production length (chosen by the data in a --target-error run) and whether that
    // run ended at --max-time before its targets (1; else 0), docs/sampler.md §6a.
    c.emplace_back("production_time");
    c.emplace_back("target_missed");
    return c;
  }();
  return columns;
}

std::string chi_table_header() { return csv_line(chi_table_columns()); }

std::string chi_table_row(const std::string& branch, const sim::SampleResult& r) {
  // The same order as chi_table_columns().
  std::string row = fmt::format("{},{:.12g}", branch, r.phi);
  auto put = [&row](const sim::Estimate& e) { row += fmt::format(",{},{}", e.mean, e.error); };
  put(r.T_S), put(r.T_L), put(r.T);
  for (const auto& e : r.chi) put(e);
  for (const auto& e : r.chi_contact) put(e);
  put(r.Z), put(r.q4), put(r.q6), put(r.psi6), put(r.F_S1);
  row += fmt::format(",{},{}", r.production_end - r.production_start, r.target.active && !r.target.reached ? 1 : 0);
  return row + "\n";
}

bool chi_table_row_missed_target(const std::string& row) {
  const auto end = row.find_last_not_of("\r\n");
  return end != std::string::npos && row[end] == '1' && end > 0 && row[end - 1] == ',';
}

std::optional<double> chi_table_row_melted_s1(const std::string& row) {
  if (row.rfind("s1,", 0) != 0) return std::nullopt;
  const auto& columns = chi_table_columns();
  const auto F = std::find(columns.begin(), columns.end(), "F_S1") - columns.begin();
  std::vector<std::string> fields;
  std::string field;
  for (std::istringstream in(row.substr(0, row.find_last_not_of("\r\n") + 1)); std::getline(in, field, ',');)
    fields.push_back(field);
  if (static_cast<std::size_t>(F) >= fields.size() || fields.size() < 2) return std::nullopt;
  if (std::stod(fields[static_cast<std::size_t>(F)]) >= theory::kMeltedFS1) return std::nullopt;
  return std::stod(fields[1]);
}

}  // namespace granmix::workflows
