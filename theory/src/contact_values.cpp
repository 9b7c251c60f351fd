#include "granmix/theory/contact_values.hpp"

#include <gsl/gsl_interp.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <array>
#include <map>
#include <mutex>
#include <numbers>
#include <sstream>

#include "granmix/core/csv.hpp"
#include "granmix/core/errors.hpp"

namespace granmix::theory {

namespace {
// Random close packing of (bidisperse) disks, phi_J ~ 0.84 (O'Hern et al.,
// PRE 68, 011306 (2003)): fluid contact-value formulas are used below it only.
constexpr double kFluidLimit = 0.84;
// A table row's phi matches a requested phi within this (granmix prints phi to 12
// digits in tables and to 17 in summaries: 0.88 and 0.8800000000000405 are one phi).
constexpr double kTablePhiTolerance = 1e-9;
// Lens model (Eq. 27): resummation exponent p and the one-component correction h, r,
// fitted to tests/data/reference_chi (all 21 mixtures, fluid points with phi <= 0.77).
constexpr double kLensP = 1.2162;
constexpr double kLensH = 0.0645;
constexpr double kLensR = 0.3846;
// S1 model (Eq. 31): prefactor kappa_ij(phi) = k0 + k1 x + k2 x^2, x = phi - 0.88, fitted
// (weighted least squares) to tests/data/s1_chi/fit.csv (alpha = 1, q = 0.476, x_S = 0.5).
constexpr double kS1ReferencePhi = 0.88;
constexpr double kS1KappaLS[3] = {0.6923, -0.9068, -7.5501};
constexpr double kS1KappaLL[3] = {0.6896, 0.6708, 22.0302};
// Inelastic enhancement (Eq. 31b): kappa_ij *= 1 + u (b1 + b2 u + b3 x), u = 1 - alpha_ij,
// fitted to the sampler at alpha = 0.97 and 0.85 (T_b = 34.175, gamma = 1), checked at 0.94.
constexpr double kS1InelasticLS[3] = {0.5842, 1.8084, -0.954};
constexpr double kS1InelasticLL[3] = {0.6574, 2.9859, -11.3108};
// Below it the S1 crystal melts (the seed's coexistence lies at phi ~ 0.83-0.86).
constexpr double kS1MinPhi = 0.84;
}  // namespace

ContactValues ContactValueModel::evaluate(const Mixture& mixture, double phi) const {
  check_mixture(mixture);
  const double lo = min_area_fraction(mixture), hi = max_area_fraction(mixture);
  const double tol = range_tolerance();
  const bool low_ok = includes_min() ? phi >= lo - tol : phi > lo;
  const bool high_ok = includes_max() ? phi <= hi + tol : phi < hi;
  if (!std::isfinite(phi) || !low_ok || !high_ok) {
    const std::string range = std::string(includes_min() ? "[" : "(") + format_number(lo) + ", " +
                              format_number(hi) + (includes_max() ? "]" : ")") + " for chi model '" +
                              name() + "'";
    throw ParameterError("phi", phi, range);
  }
  return evaluate_unchecked(mixture, std::clamp(phi, lo, hi));
}

std::string to_string(Phase phase) { return phase == Phase::s1 ? "s1" : "fluid"; }

Phase parse_phase(const std::string& name) {
  if (name == "fluid") return Phase::fluid;
  if (name == "s1") return Phase::s1;
  throw ParameterError("branch", name, "{fluid, s1}");
}

double lens_area(double a, double b, double d) {
  if (d >= a + b) return 0.0;
  if (d <= std::abs(a - b)) return std::numbers::pi * std::min(a, b) * std::min(a, b);
  // Two circular segments minus nothing: Eq. (26b).
  const double ca = std::clamp((d * d + a * a - b * b) / (2.0 * d * a), -1.0, 1.0);
  const double cb = std::clamp((d * d + b * b - a * a) / (2.0 * d * b), -1.0, 1.0);
  const double k = (-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b);
  return a * a * std::acos(ca) + b * b * std::acos(cb) - 0.5 * std::sqrt(std::max(0.0, k));
}

ContactValues first_order_chi_coefficients(const Mixture& m) {
  m.validate();
  // Eq. (26): y_ij(sigma_ij) = 1 + sum_k n_k A(sigma_ik, sigma_jk; sigma_ij) + O(n^2),
  // n_k = x_k n, n = 4 phi / (pi M2).
  double M2 = 0.0;
  for (int k = 0; k < kSpecies; ++k) M2 += m.number_fraction(k) * m.diameter(k) * m.diameter(k);
  auto c = [&](int i, int j) {
    double sum = 0.0;
    for (int k = 0; k < kSpecies; ++k)
      sum += m.number_fraction(k) * lens_area(m.contact_distance(i, k), m.contact_distance(j, k), m.contact_distance(i, j));
    return 4.0 / (std::numbers::pi * M2) * sum;
  };
  return {c(kSmall, kSmall), c(kSmall, kLarge), c(kLarge, kLarge)};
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

// The mixtures of the alpha = 1 reference table (tests/data/reference_chi): q in [0.3, 1],
// x_S in [0.25, 0.75], sigma_LS between sqrt(q) and (1 + q)/2. "" inside, else what is outside.
std::string outside_reference_mixtures(const Mixture& m) {
  const double q = m.size_ratio, s = m.contact_distance(kSmall, kLarge);
  std::string out;
  auto add = [&out](const std::string& what) { out += (out.empty() ? "" : ", ") + what; };
  if (q < 0.3 - 1e-12) add("q = " + format_number(q) + " < 0.3");
  if (m.small_fraction < 0.25 - 1e-12 || m.small_fraction > 0.75 + 1e-12)
    add("x_S = " + format_number(m.small_fraction) + " outside [0.25, 0.75]");
  if (s < std::sqrt(q) - 1e-12 || s > (1 + q) / 2 + 1e-12)
    add("sigma_LS = " + format_number(s) + " outside [sqrt(q), (1 + q)/2]");
  return out.empty() ? "" : "a mixture unlike the checked ones (" + out + ")";
}
std::string join_caveats(const std::string& a, const std::string& b) {
  return a.empty() ? b : b.empty() ? a : a + "; " + b;
}

double henderson(double phi) { return (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi)); }

// Eq. (27): the lens fluid model. chi_ij = B_ij(phi) exp[e_ij phi^2/(1-phi)^p - h phi^3/(1-phi)^r],
// B_ij = 1/(1-phi) + (c_ij - 1) phi/(1-phi)^2, e_ij = d_ij - 2 c_ij + 1: exact to second
// order in phi for any sigma_LS; p, h, r fitted once to the alpha = 1 reference table.
class LensFluidChi final : public ContactValueModel {
 public:
  std::string name() const override { return "lens"; }
  std::string validity() const override {
    return "fluid of binary disks, any q, x_S, sigma_LS in [q, 1]; exact to second order in phi (docs Eqs. 26-28); "
           "against the alpha = 1 sampler (tests/data/reference_chi, 21 mixtures): within 1.5 % for phi <= 0.5, "
           "3.5 % to 0.6, 5 % to 0.65; up to 9 % at 0.7 and 25 % at 0.8 (docs/kinetic-theory.md §4a)";
  }
  double max_area_fraction(const Mixture&) const override { return kFluidLimit; }
  std::string caveat(const Mixture& m, double phi) const override {
    const std::string far = phi > 0.65 + 1e-12 ? "phi > 0.65, beyond where it was checked within 5 % (it is up to 9 % "
                                                 "off at 0.7 and 25 % at 0.8; measure chi there: granmix scan)"
                                               : "";
    const std::string other = outside_reference_mixtures(m);
    return join_caveats(far, other.empty() ? "" : other + ": exact to second order, the higher orders untested");
  }

 protected:
  ContactValues evaluate_unchecked(const Mixture& m, double phi) const override {
    const auto [c, d] = coefficients(m);
    const double u = 1.0 - phi;
    auto chi = [&](double cij, double dij) {
      const double base = 1.0 / u + (cij - 1.0) * phi / (u * u);
      const double e = dij - 2.0 * cij + 1.0;
      return base * std::exp(e * phi * phi / std::pow(u, kLensP) - kLensH * phi * phi * phi / std::pow(u, kLensR));
    };
    return {chi(c.SS, d.SS), chi(c.LS, d.LS), chi(c.LL, d.LL)};
  }

 private:
  // The coefficients depend on the mixture only; the second-order quadrature costs
  // ~0.1 s, so they are kept for the last mixture seen (fits and phi scans reuse it).
  std::pair<ContactValues, ContactValues> coefficients(const Mixture& m) const {
    const std::array<double, 3> key = {m.size_ratio, m.small_fraction, m.contact_distance(kSmall, kLarge)};
    std::lock_guard<std::mutex> lock(mutex_);
    if (!cached_ || key != key_) {
      value_ = {first_order_chi_coefficients(m), second_order_chi_coefficients(m)};
      key_ = key;
      cached_ = true;
    }
    return value_;
  }
  mutable std::mutex mutex_;
  mutable bool cached_ = false;
  mutable std::array<double, 3> key_{};
  mutable std::pair<ContactValues, ContactValues> value_;
};

class HendersonChi final : public ContactValueModel {
 public:
  std::string name() const override { return "henderson"; }
  std::string validity() const override {
    return "one-component hard-disk fluid; against the alpha = 1 sampler at q = 1: within 1.5 % for phi <= 0.5, "
           "2.5 % to 0.65 (the fluid orders above ~0.70)";
  }
  double max_area_fraction(const Mixture&) const override { return kFluidLimit; }
  std::string caveat(const Mixture& m, double phi) const override {
    return join_caveats(m.size_ratio < 1 ? "a one-component model applied to a mixture (q = " + format_number(m.size_ratio) +
                                               "): chi_SS = chi_LS = chi_LL; use the default model (lens)"
                                         : "",
                        phi > 0.65 + 1e-12 ? "phi > 0.65, beyond where it was checked (one-component disks order "
                                             "above ~0.70)"
                                           : "");
  }

 protected:
  ContactValues evaluate_unchecked(const Mixture&, double phi) const override {
    const double chi = henderson(phi);
    return {chi, chi, chi};
  }
};

class JenkinsManciniChi final : public ContactValueModel {
 public:
  std::string name() const override { return "jenkins-mancini"; }
  std::string validity() const override {
    return "fluid of additive binary disks; against the alpha = 1 sampler (tests/data/reference_chi): within 3 % "
           "for phi <= 0.5 and 4 % to 0.7 (additive and one-component mixtures)";
  }
  double max_area_fraction(const Mixture&) const override { return kFluidLimit; }
  std::string caveat(const Mixture& m, double phi) const override {
    std::string c;
    if (m.contact_rule != ContactRule::additive && m.size_ratio < 1)
      c = "a model of additive mixtures, evaluated with additive sigma_ij for this non-additive one (13 % too "
          "steep in chi_SS at first order; use --chi-model lens)";
    else if (const std::string other = outside_reference_mixtures(m); !other.empty())
      c = other;
    return join_caveats(c, phi > 0.7 + 1e-12 ? "phi > 0.7, beyond where it was checked within 4 %" : "");
  }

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

// Eq. (30)-(31): S1 bond free-volume theory. Valid at x_S = 0.5 (one S per L).
class S1CellChi final : public ContactValueModel {
 public:
  explicit S1CellChi(const Restitution& restitution) : restitution_(restitution) { restitution_.validate(); }
  std::string name() const override { return "s1-cell"; }
  std::string validity() const override {
    return "S1 crystal, x_S = 0.5; bond free-volume theory (docs Eq. 30) with the prefactor fitted to the "
           "sampler at q = 0.476, alpha = 1, and its inelastic factor at alpha = 0.85, 0.97 in the "
           "collision-dominated regime (Eq. 31); within 3 % of held-out runs for 0.84 <= phi <= 0.93, "
           "alpha in {1, 0.94}, at q = 0.476";
  }
  void check_mixture(const Mixture& m) const override {
    m.validate();
    if (std::abs(m.small_fraction - 0.5) > 1e-12)
      throw ParameterError("xs", m.small_fraction, "{0.5} for chi model 's1-cell' (the S1 cell holds one S per L)");
  }
  double min_area_fraction(const Mixture&) const override { return kS1MinPhi; }
  double max_area_fraction(const Mixture& m) const override { return s1_close_packing(m).area_fraction; }
  std::string caveat(const Mixture& m, double phi) const override {
    std::string c;
    if (std::abs(m.size_ratio - 0.476) > 1e-9) c = "its prefactor was fitted and checked at q = 0.476 only";
    if (std::abs(m.contact_distance(kSmall, kLarge) - std::sqrt(m.size_ratio)) > 1e-12)
      c = join_caveats(c, "checked with sigma_LS = sqrt(q) only");
    if (phi > 0.93 + 1e-12) c = join_caveats(c, "phi > 0.93, beyond the densest crystal checked");
    const double alpha_min = std::min(restitution_.LS, restitution_.LL);
    if (alpha_min < 0.85 - 1e-12)
      c = join_caveats(c, "alpha = " + format_number(alpha_min) + " < 0.85, below the runs its inelastic factor was "
                              "fitted to");
    return c;
  }

 protected:
  bool includes_min() const override { return true; }
  bool includes_max() const override { return false; }
  ContactValues evaluate_unchecked(const Mixture& m, double phi) const override {
    // Square L lattice with one S per cell: a^2 holds one L and one S (Eq. 29).
    const double a = s1_lattice_constant(m, phi);
    const double n_j = 1.0 / (a * a);  // n_S = n_L = n / 2
    auto bond = [&](double distance, double sigma, double kappa) {
      // Eq. (30): chi = kappa z / (2 pi sigma n_j h), z = 4 bonds, h = distance - sigma.
      return kappa * 4.0 / (2.0 * std::numbers::pi * sigma * n_j * (distance - sigma));
    };
    const double x = phi - kS1ReferencePhi;
    auto kappa = [x](const double k[3], const double b[3], double alpha) {
      const double u = 1.0 - alpha;
      return (k[0] + x * (k[1] + x * k[2])) * (1.0 + u * (b[0] + b[1] * u + b[2] * x));
    };
    ContactValues v;
    v.SS = 0.0;  // S sit in distinct cells, a apart, and a > sigma_SS: they never touch
    v.LS = bond(a / std::sqrt(2.0), m.contact_distance(kSmall, kLarge), kappa(kS1KappaLS, kS1InelasticLS, restitution_.LS));
    v.LL = bond(a, m.contact_distance(kLarge, kLarge), kappa(kS1KappaLL, kS1InelasticLL, restitution_.LL));
    return v;
  }

 private:
  Restitution restitution_;
};

class TableChi final : public ContactValueModel {
 public:
  TableChi(std::vector<ChiTableRow> rows, std::string source, std::optional<ChiTableOrigin> origin)
      : rows_(std::move(rows)), source_(std::move(source)), origin_(std::move(origin)) {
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
  const ChiTableOrigin* origin() const override { return origin_ ? &*origin_ : nullptr; }
  const std::vector<double>& area_fractions() const { return phi_; }
  double min_area_fraction(const Mixture&) const override { return phi_.front(); }
  double max_area_fraction(const Mixture&) const override { return phi_.back(); }

 protected:
  bool includes_min() const override { return true; }
  double range_tolerance() const override { return kTablePhiTolerance; }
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
  std::optional<ChiTableOrigin> origin_;
  std::vector<double> phi_;
  std::vector<double> columns_[3];
  gsl_interp* interp_[3] = {nullptr, nullptr, nullptr};
};


}  // namespace

std::unique_ptr<ContactValueModel> make_constant_chi(const ContactValues& values) {
  return std::make_unique<ConstantChi>(values);
}
std::unique_ptr<ContactValueModel> make_henderson_chi() { return std::make_unique<HendersonChi>(); }
std::unique_ptr<ContactValueModel> make_jenkins_mancini_chi() { return std::make_unique<JenkinsManciniChi>(); }
std::unique_ptr<ContactValueModel> make_table_chi(std::vector<ChiTableRow> rows, std::string source,
                                                  std::optional<ChiTableOrigin> origin) {
  return std::make_unique<TableChi>(std::move(rows), std::move(source), std::move(origin));
}

void check_chi_origin(const ContactValueModel& model, const Mixture& mixture, const Restitution& restitution,
                      const Driving& driving, const std::vector<std::string>& free) {
  if (const ChiTableOrigin* o = model.origin()) check_table_model(*o, mixture, restitution, driving, free);
}

void check_table_model(const ChiTableOrigin& origin, const Mixture& mixture, const Restitution& restitution,
                       const Driving& driving, const std::vector<std::string>& free) {
  const ChiTableOrigin* o = &origin;
  auto is_free = [&](const char* name) { return std::find(free.begin(), free.end(), name) != free.end(); };
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); };
  auto refuse = [&](const std::string& what, const std::string& theirs, const std::string& mine) {
    throw InputError("the chi table " + o->table + " was made with " + what + " = " + theirs + ", this use has " +
                     what + " = " + mine + ": its chi_ij describe that model only (use the table's model, e.g. "
                     "granmix.chi_table_model(path), or read it with override_table_model=True to insist)");
  };
  auto number = [&](const std::string& what, double theirs, double mine) {
    if (!same(theirs, mine)) refuse(what, format_number(theirs), format_number(mine));
  };
  const Mixture& m = o->mixture;
  number("q", m.size_ratio, mixture.size_ratio);
  number("xs", m.small_fraction, mixture.small_fraction);
  number("sigma_LS", m.contact_distance(kSmall, kLarge), mixture.contact_distance(kSmall, kLarge));
  number("mass_ratio", m.mass(kSmall), mixture.mass(kSmall));
  if (!is_free("alpha")) {
    number("alpha_SS", o->restitution.SS, restitution.SS);
    number("alpha_LS", o->restitution.LS, restitution.LS);
    number("alpha_LL", o->restitution.LL, restitution.LL);
  }
  if (o->driving.model != driving.model) refuse("driving", to_string(o->driving.model), to_string(driving.model));
  if (!is_free("Tb")) number("Tb", o->driving.bath_temperature, driving.bath_temperature);
  if (!is_free("gamma")) number("gamma", o->driving.gamma, driving.gamma);
  number("delta", o->driving.delta, driving.delta);
}

std::vector<double> table_area_fractions(const ContactValueModel& model) {
  if (const auto* t = dynamic_cast<const TableChi*>(&model)) return t->area_fractions();
  return {};
}

std::unique_ptr<ContactValueModel> make_lens_fluid_chi() { return std::make_unique<LensFluidChi>(); }
std::unique_ptr<ContactValueModel> make_s1_cell_chi(const Restitution& restitution) {
  return std::make_unique<S1CellChi>(restitution);
}
std::unique_ptr<ContactValueModel> make_default_chi(Phase phase, const Mixture& mixture, const Restitution& restitution) {
  if (phase == Phase::s1) return make_s1_cell_chi(restitution);
  return mixture.contact_rule == ContactRule::additive ? make_jenkins_mancini_chi() : make_lens_fluid_chi();
}

std::unique_ptr<ContactValueModel> make_chi_model(const std::string& name, const Restitution& restitution) {
  if (name == "lens") return make_lens_fluid_chi();
  if (name == "henderson") return make_henderson_chi();
  if (name == "jenkins-mancini" || name == "jm" || name == "syl") return make_jenkins_mancini_chi();
  if (name == "s1-cell") return make_s1_cell_chi(restitution);
  throw ParameterError("chi-model", name, "{lens, henderson, jenkins-mancini, s1-cell}");
}

std::string melted_s1_note(const std::vector<double>& phis) {
  std::string list;
  for (double phi : phis) list += (list.empty() ? "" : ", ") + format_number(phi);
  return "s1 rows at phi = " + list + " have F_S1 < " + format_number(kMeltedFS1) + " (the crystal melted)";
}

std::vector<ChiTableRow> read_chi_table(const std::string& path, const std::string& branch, std::vector<double>* melted) {
  const CsvTable table = CsvTable::read(path, "chi table");
  const char* required[] = {"phi", "chi_SS", "chi_LS", "chi_LL"};
  size_t index[4];
  for (int k = 0; k < 4; ++k) {
    const auto c = table.column(required[k]);
    if (!c)
      throw InputError(path + ": missing column '" + required[k] + "' in the header (line " +
                       std::to_string(table.header_line()) + ")");
    index[k] = *c;
  }
  const auto branch_column = table.column("branch");
  const bool has_branch = branch_column.has_value();
  const auto order_column = table.column("F_S1");
  std::vector<double> melted_phi;
  std::vector<ChiTableRow> rows;
  std::map<std::string, int> branches_seen;
  for (const CsvRow& row : table.rows()) {
    if (has_branch) {
      const std::string& b = row.fields[*branch_column];
      ++branches_seen[b];
      if (!branch.empty() && b != branch) continue;
    }
    double values[4];
    for (int k = 0; k < 4; ++k) values[k] = table.number(row, index[k]);
    if (!(values[0] > 0.0 && values[0] < 1.0))
      throw InputError(table.where(row, index[0]) + " = " + format_number(values[0]) + " is outside (0, 1)");
    if (has_branch && order_column && row.fields[*branch_column] == "s1" && table.number(row, *order_column) < kMeltedFS1) {
      melted_phi.push_back(values[0]);
      continue;
    }
    for (int k = 1; k < 4; ++k)
      if (values[k] < 0.0)
        throw InputError(table.where(row, index[k]) + " = " + format_number(values[k]) +
                         " is negative (allowed [0, inf))");
    rows.push_back({values[0], values[1], values[2], values[3]});
  }
  if (has_branch && branch.empty() && branches_seen.size() > 1) {
    std::string names;
    for (auto& [b, n] : branches_seen) names += (names.empty() ? "" : ", ") + b;
    throw InputError(path + ": the table holds several branches (" + names + "); choose one with --branch");
  }
  if (has_branch && !branch.empty() && rows.empty() && !melted_phi.empty()) {
    std::string phis;
    for (double phi : melted_phi) phis += (phis.empty() ? "" : ", ") + format_number(phi);
    throw InputError(path + ": every " + branch + " row melted during its run (F_S1 < " + format_number(kMeltedFS1) +
                     " at phi = " + phis + "): no crystal contact values in it");
  }
  if (has_branch && !branch.empty() && rows.empty())
    throw InputError(path + ": no rows with branch '" + branch + "'");
  if (melted) melted->insert(melted->end(), melted_phi.begin(), melted_phi.end());
  if (!has_branch && !branch.empty())
    throw InputError(path + ": --branch " + branch + " given but the table has no 'branch' column");
  return rows;
}

std::string chi_table_branch_for(const std::string& chi_table, const std::vector<double>& phis) {
  if (phis.empty()) return "";
  try {
    read_chi_table(chi_table, "");
    return "";  // one branch (or none named): nothing to choose
  } catch (const InputError& e) {
    if (std::string(e.what()).find("several branches") == std::string::npos) throw;
  }
  // A table of both branches (scan --branch auto): the branch whose rows span every phi asked for.
  std::vector<std::string> spanning, ranges;
  for (const char* b : {"fluid", "s1"}) {
    std::vector<double> rows;
    try {
      for (const auto& r : read_chi_table(chi_table, b)) rows.push_back(r.phi);
    } catch (const InputError&) {
      continue;  // no rows of it (or every S1 row melted)
    }
    const auto [lo, hi] = std::minmax_element(rows.begin(), rows.end());
    ranges.push_back(std::string(b) + " " + format_number(*lo) + " .. " + format_number(*hi));
    if (std::all_of(phis.begin(), phis.end(), [&](double x) { return x >= *lo - 1e-9 && x <= *hi + 1e-9; }))
      spanning.emplace_back(b);
  }
  if (spanning.size() == 1) return spanning.front();
  std::string list;
  for (const auto& r : ranges) list += (list.empty() ? "" : "; ") + r;
  throw ParameterError("branch", "missing",
                       "{fluid, s1}: " + chi_table + " holds both branches (" + list + ") and " +
                           (spanning.empty() ? "neither spans" : "both span") + " the phi asked for");
}

}  // namespace granmix::theory
