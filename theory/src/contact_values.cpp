#include "granmix/theory/contact_values.hpp"

#include <gsl/gsl_interp.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "granmix/theory/errors.hpp"

namespace granmix::theory {

namespace {
// Random close packing of (bidisperse) disks, phi_J ~ 0.84 (O'Hern et al.,
// PRE 68, 011306 (2003)): fluid contact-value formulas are used below it only.
constexpr double kFluidLimit = 0.84;
}  // namespace

ContactValues ContactValueModel::evaluate(const Mixture& mixture, double phi) const {
  const double lo = min_area_fraction(mixture), hi = max_area_fraction(mixture);
  const bool low_ok = includes_min() ? phi >= lo : phi > lo;
  if (!std::isfinite(phi) || !low_ok || !(phi <= hi && (phi < hi || includes_min()))) {
    const std::string range = std::string(includes_min() ? "[" : "(") + format_number(lo) + ", " +
                              format_number(hi) + (includes_min() ? "]" : ")") + " for chi model '" +
                              name() + "'";
    throw ParameterError("phi", phi, range);
  }
  return evaluate_unchecked(mixture, phi);
}

namespace {

class ConstantChi final : public ContactValueModel {
 public:
  explicit ConstantChi(const ContactValues& v) : values_(v) { values_.validate(); }
  std::string name() const override { return "constant"; }
  double max_area_fraction(const Mixture&) const override { return 1.0; }

 protected:
  ContactValues evaluate_unchecked(const Mixture&, double) const override { return values_; }

 private:
  ContactValues values_;
};

double henderson(double phi) { return (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi)); }

class HendersonChi final : public ContactValueModel {
 public:
  std::string name() const override { return "henderson"; }
  double max_area_fraction(const Mixture&) const override { return kFluidLimit; }

 protected:
  ContactValues evaluate_unchecked(const Mixture&, double phi) const override {
    const double chi = henderson(phi);
    return {chi, chi, chi};
  }
};

class JenkinsManciniChi final : public ContactValueModel {
 public:
  std::string name() const override { return "jenkins-mancini"; }
  double max_area_fraction(const Mixture&) const override { return kFluidLimit; }

 protected:
  ContactValues evaluate_unchecked(const Mixture& m, double phi) const override {
    // Eq. (20): chi_ij = 1/(1-phi) + (9/16) phi/(1-phi)^2 * z_ij,
    // z_ij = (2 sigma_i sigma_j / (sigma_i + sigma_j)) * M1 / M2, M_k = sum x_k sigma_k^k.
    double M1 = 0.0, M2 = 0.0;
    for (int k = 0; k < kSpecies; ++k) {
      M1 += m.number_fraction(k) * m.diameter(k);
      M2 += m.number_fraction(k) * m.diameter(k) * m.diameter(k);
    }
    auto chi = [&](int i, int j) {
      const double si = m.diameter(i), sj = m.diameter(j);
      const double z = 2.0 * si * sj / (si + sj) * M1 / M2;
      return 1.0 / (1.0 - phi) + 9.0 / 16.0 * phi / ((1.0 - phi) * (1.0 - phi)) * z;
    };
    return {chi(kSmall, kSmall), chi(kSmall, kLarge), chi(kLarge, kLarge)};
  }
};

class TableChi final : public ContactValueModel {
 public:
  TableChi(std::vector<ChiTableRow> rows, std::string source) : rows_(std::move(rows)), source_(std::move(source)) {
    if (rows_.empty()) throw InputError(source_ + ": the chi table has no rows");
    std::sort(rows_.begin(), rows_.end(), [](auto& a, auto& b) { return a.phi < b.phi; });
    for (size_t k = 1; k < rows_.size(); ++k)
      if (rows_[k].phi == rows_[k - 1].phi)
        throw InputError(source_ + ": phi = " + format_number(rows_[k].phi) +
                         " appears twice (one row per phi; select a branch with --branch)");
    for (const auto& row : rows_) {
      phi_.push_back(row.phi);
      columns_[0].push_back(row.SS);
      columns_[1].push_back(row.LS);
      columns_[2].push_back(row.LL);
      for (double v : {row.SS, row.LS, row.LL})
        if (!(v >= 0.0) || !std::isfinite(v))
          throw InputError(source_ + ": chi value " + format_number(v) + " at phi = " +
                           format_number(row.phi) + " is outside [0, inf)");
    }
    if (rows_.size() == 1) return;  // valid at its one phi only, no interpolation
    const gsl_interp_type* type = rows_.size() >= 3 ? gsl_interp_steffen : gsl_interp_linear;
    for (int c = 0; c < 3; ++c) {
      interp_[c] = gsl_interp_alloc(type, phi_.size());
      gsl_interp_init(interp_[c], phi_.data(), columns_[c].data(), phi_.size());
    }
  }
  ~TableChi() override {
    for (auto* p : interp_)
      if (p) gsl_interp_free(p);
  }
  TableChi(const TableChi&) = delete;
  TableChi& operator=(const TableChi&) = delete;

  std::string name() const override { return "table:" + source_; }
  const std::vector<double>& area_fractions() const { return phi_; }
  double min_area_fraction(const Mixture&) const override { return phi_.front(); }
  double max_area_fraction(const Mixture&) const override { return phi_.back(); }

 protected:
  bool includes_min() const override { return true; }
  ContactValues evaluate_unchecked(const Mixture&, double phi) const override {
    if (rows_.size() == 1) return {rows_[0].SS, rows_[0].LS, rows_[0].LL};
    double v[3];
    for (int c = 0; c < 3; ++c) {
      // Steffen interpolation is monotone between points: a positive table stays positive.
      v[c] = std::max(0.0, gsl_interp_eval(interp_[c], phi_.data(), columns_[c].data(), phi, nullptr));
    }
    return {v[0], v[1], v[2]};
  }

 private:
  std::vector<ChiTableRow> rows_;
  std::string source_;
  std::vector<double> phi_;
  std::vector<double> columns_[3];
  gsl_interp* interp_[3] = {nullptr, nullptr, nullptr};
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    // trim spaces and a trailing CR
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    fields.push_back(b == std::string::npos ? "" : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

}  // namespace

std::unique_ptr<ContactValueModel> make_constant_chi(const ContactValues& values) {
  return std::make_unique<ConstantChi>(values);
}
std::unique_ptr<ContactValueModel> make_henderson_chi() { return std::make_unique<HendersonChi>(); }
std::unique_ptr<ContactValueModel> make_jenkins_mancini_chi() { return std::make_unique<JenkinsManciniChi>(); }
std::unique_ptr<ContactValueModel> make_table_chi(std::vector<ChiTableRow> rows, std::string source) {
  return std::make_unique<TableChi>(std::move(rows), std::move(source));
}

std::vector<double> table_area_fractions(const ContactValueModel& model) {
  if (const auto* t = dynamic_cast<const TableChi*>(&model)) return t->area_fractions();
  return {};
}

std::unique_ptr<ContactValueModel> make_chi_model(const std::string& name) {
  if (name == "henderson") return make_henderson_chi();
  if (name == "jenkins-mancini" || name == "jm" || name == "syl") return make_jenkins_mancini_chi();
  throw ParameterError("chi-model", name, "{henderson, jenkins-mancini}");
}

std::vector<ChiTableRow> read_chi_table(const std::string& path, const std::string& branch) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the chi table");
  std::string line;
  int line_number = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    header = split_csv_line(line);
    break;
  }
  if (header.empty()) throw InputError(path + ": empty file, expected a CSV header with phi,chi_SS,chi_LS,chi_LL");
  std::map<std::string, size_t> column;
  for (size_t c = 0; c < header.size(); ++c) column[header[c]] = c;
  const char* required[] = {"phi", "chi_SS", "chi_LS", "chi_LL"};
  for (const char* name : required)
    if (!column.count(name))
      throw InputError(path + ": missing column '" + name + "' in the header (line " +
                       std::to_string(line_number) + ")");
  const bool has_branch = column.count("branch") > 0;
  std::vector<ChiTableRow> rows;
  std::map<std::string, int> branches_seen;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const auto fields = split_csv_line(line);
    if (fields.size() != header.size())
      throw InputError(path + ":" + std::to_string(line_number) + ": expected " + std::to_string(header.size()) +
                       " fields, found " + std::to_string(fields.size()));
    if (has_branch) {
      const std::string& b = fields[column["branch"]];
      ++branches_seen[b];
      if (!branch.empty() && b != branch) continue;
    }
    double values[4];
    for (int k = 0; k < 4; ++k) {
      const std::string& text = fields[column[required[k]]];
      char* end = nullptr;
      values[k] = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(values[k]))
        throw InputError(path + ":" + std::to_string(line_number) + ": column '" + required[k] + "' holds '" + text +
                         "', not a finite number");
    }
    if (!(values[0] > 0.0 && values[0] < 1.0))
      throw InputError(path + ":" + std::to_string(line_number) + ": column 'phi' = " + format_number(values[0]) +
                       " is outside (0, 1)");
    for (int k = 1; k < 4; ++k)
      if (values[k] < 0.0)
        throw InputError(path + ":" + std::to_string(line_number) + ": column '" + required[k] + "' = " +
                         format_number(values[k]) + " is negative (allowed [0, inf))");
    rows.push_back({values[0], values[1], values[2], values[3]});
  }
  if (has_branch && branch.empty() && branches_seen.size() > 1) {
    std::string names;
    for (auto& [b, n] : branches_seen) names += (names.empty() ? "" : ", ") + b;
    throw InputError(path + ": the table holds several branches (" + names + "); choose one with --branch");
  }
  if (has_branch && !branch.empty() && rows.empty())
    throw InputError(path + ": no rows with branch '" + branch + "'");
  if (!has_branch && !branch.empty())
    throw InputError(path + ": --branch " + branch + " given but the table has no 'branch' column");
  return rows;
}

}  // namespace granmix::theory
