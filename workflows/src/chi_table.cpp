#include "granmix/workflows/chi_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include "granmix/theory/contact_values.hpp"

#include "granmix/core/csv.hpp"
#include "granmix/core/errors.hpp"

namespace granmix::workflows {

std::string chi_table_preamble(const nlohmann::json& provenance) {
  return "# granmix-chi-table " + std::to_string(kChiTableFormatVersion) + " " + provenance.dump() + "\n";
}

std::optional<nlohmann::json> read_chi_table_provenance(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the chi table");
  std::string line;
  const std::string tag = "# granmix-chi-table ";
  while (std::getline(in, line)) {
    if (line.rfind(tag, 0) == 0) {
      std::istringstream rest(line.substr(tag.size()));
      int version = 0;
      rest >> version;
      if (version != kChiTableFormatVersion)
        throw InputError(path + ": chi-table format " + std::to_string(version) + ", this granmix reads format " +
                         std::to_string(kChiTableFormatVersion) + " (regenerate the table with this version)");
      std::string json_text;
      std::getline(rest, json_text);
      try {
        const auto j = nlohmann::json::parse(json_text);
        return j.at("parameters");
      } catch (const std::exception& e) {
        throw InputError(path + ":1: the model line is not valid granmix provenance JSON (" + e.what() + ")");
      }
    }
    if (line.empty() || line[0] == '#') continue;
    // The first non-comment line is the header. granmix's format 1 (before tables
    // carried their model) wrote these exact contact-route columns and no model line.
    if (line.rfind("branch,phi,T_S,", 0) == 0 && line.find("chi_SS_contact") != std::string::npos &&
        line.find("psi6") == std::string::npos)
      throw InputError(path + ": a chi table written by granmix before chi-table format " +
                       std::to_string(kChiTableFormatVersion) +
                       " (no model line): regenerate it with this version (granmix scan / sample)");
    break;
  }
  return std::nullopt;
}


std::optional<theory::ChiTableOrigin> chi_table_origin(const std::string& path) {
  const auto p = read_chi_table_provenance(path);
  if (!p) return std::nullopt;
  auto number = [&](const char* key) {
    if (!p->contains(key) || !(*p)[key].is_number())
      throw InputError(path + ": the table's model line lacks '" + key + "'");
    return (*p)[key].get<double>();
  };
  theory::ChiTableOrigin o;
  o.table = path;
  o.mixture.size_ratio = number("q");
  o.mixture.small_fraction = number("xs");
  o.mixture.mass_ratio = number("mass_ratio");
  const std::string rule = p->value("contact_rule", std::string());
  o.mixture.contact_rule = rule == "additive"    ? ContactRule::additive
                           : rule == "geometric" ? ContactRule::geometric
                                                 : ContactRule::explicit_value;
  if (o.mixture.contact_rule == ContactRule::explicit_value) o.mixture.explicit_sigma_LS = number("sigma_LS");
  o.restitution = {number("alpha_SS"), number("alpha_LS"), number("alpha_LL")};
  o.driving.bath_temperature = number("Tb");
  o.driving.gamma = number("gamma");
  if (p->contains("delta") && (*p)["delta"].is_number()) o.driving.delta = (*p)["delta"].get<double>();
  const std::string driving = p->value("driving", std::string("langevin"));
  // The sampler's "delta" is the Delta model on top of the Langevin bath (docs/kinetic-theory.md Eq. 40).
  if (driving == "white-noise") o.driving.model = DrivingModel::white_noise;
  else if (driving != "langevin" && driving != "delta")
    throw InputError(path + ": the table's model line has driving = '" + driving + "' (langevin, white-noise, delta)");
  return o;
}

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

ScanChiTable scan_chi_table(const nlohmann::json& provenance, const std::vector<std::string>& rows) {
  ScanChiTable t;
  t.text = (provenance.is_null() ? std::string() : chi_table_preamble(provenance)) + chi_table_header();
  for (const auto& row : rows) {
    t.text += row;
    ++t.rows;
    t.missed_targets += chi_table_row_missed_target(row);
    if (const auto phi = chi_table_row_melted_s1(row)) t.melted_s1.push_back(*phi);
  }
  if (!t.melted_s1.empty()) {
    std::string list;
    for (double phi : t.melted_s1) list += (list.empty() ? "" : ", ") + format_number(phi);
    t.notes.push_back("note: the S1 crystal melted at phi = " + list + " (F_S1 < " + format_number(theory::kMeltedFS1) +
                      "): those s1 rows are fluid states; predict, fit and the table readers leave them out");
  }
  if (t.missed_targets)
    t.notes.push_back(fmt::format("warning: {} of {} points reached the production limit (--max-time, max_time) "
                                  "before their target errors (column target_missed = 1; their errors are the "
                                  "achieved ones): raise it",
                                  t.missed_targets, t.rows));
  return t;
}

}  // namespace granmix::workflows
