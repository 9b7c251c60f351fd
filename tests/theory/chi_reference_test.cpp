// The chi models against the sampler's measured contact values (tests/data/README.md):
// one test body per model, over the mixtures and phi it claims to describe.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/theory/steady_state.hpp"

using namespace granmix::theory;

namespace {

std::string data_dir() { return std::string(GRANMIX_TEST_DATA_DIR); }

// One granmix chi table: its model line's q, x_S, contact rule, alpha and T_b, and its columns.
struct Table {
  double q = 0, xs = 0, alpha = 1, Tb = 0;
  std::string rule;
  std::vector<std::map<std::string, double>> rows;
};

double json_number(const std::string& line, const std::string& key) {
  const auto at = line.find("\"" + key + "\":");
  REQUIRE(at != std::string::npos);
  return std::stod(line.substr(at + key.size() + 3));
}

Table read_table(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  Table t;
  std::string line;
  std::getline(in, line);
  REQUIRE(line.rfind("# granmix-chi-table 2 ", 0) == 0);
  t.q = json_number(line, "q");
  t.xs = json_number(line, "xs");
  t.alpha = json_number(line, "alpha_LL");
  t.Tb = json_number(line, "Tb");
  t.rule = line.find("\"contact_rule\":\"additive\"") != std::string::npos ? "additive" : "geometric";
  std::getline(in, line);
  std::vector<std::string> header;
  std::string field;
  for (std::istringstream h(line); std::getline(h, field, ',');) header.push_back(field);
  while (std::getline(in, line)) {
    std::map<std::string, double> row;
    std::istringstream r(line);
    for (size_t c = 0; c < header.size() && std::getline(r, field, ','); ++c)
      if (header[c] != "branch") row[header[c]] = std::stod(field);
    t.rows.push_back(row);
  }
  return t;
}

Mixture mixture_of(const Table& t) {
  Mixture m;
  m.size_ratio = t.q;
  m.small_fraction = t.xs;
  m.contact_rule = t.rule == "additive" ? ContactRule::additive : ContactRule::geometric;
  return m;
}

// Every fluid point of the alpha = 1 reference (homogeneous: psi6 < 0.1, docs §4).
struct ReferencePoint {
  Mixture mixture;
  std::string name;
  double phi;
  double chi[3], error[3];
};
std::vector<ReferencePoint> reference_points() {
  std::vector<ReferencePoint> out;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir() + "/reference_chi")) {
    if (entry.path().extension() != ".csv") continue;
    const Table t = read_table(entry.path().string());
    for (const auto& r : t.rows) {
      if (r.at("psi6") >= 0.1) continue;
      std::string name = entry.path().stem().string();  // q0.3_xs0.5_geometric_dense: one case, two runs
      name = name.substr(0, name.rfind('_'));
      ReferencePoint p{mixture_of(t), name, r.at("phi"), {}, {}};
      const char* pairs[3] = {"chi_SS", "chi_LS", "chi_LL"};
      for (int k = 0; k < 3; ++k) p.chi[k] = r.at(pairs[k]), p.error[k] = r.at(std::string(pairs[k]) + "_err");
      out.push_back(p);
    }
  }
  return out;
}

// What each fluid model claims (its validity() and docs §4): mixtures, and the largest
// deviation beyond three standard errors of the reference up to each phi.
struct Claim {
  std::string model;
  bool additive_only, one_component_only;
  std::vector<std::pair<double, double>> limits;  // (phi_max, relative tolerance)
};

}  // namespace

TEST_CASE("the reference table covers every mixture it promises", "[chi][reference]") {
  const auto points = reference_points();
  std::map<std::string, int> per_case;
  for (const auto& p : points) ++per_case[p.name];
  // q in {0.3, 0.476, 0.7} x x_S in {0.25, 0.5, 0.75} x {sqrt(q), additive} + q = 1 x 3.
  CHECK(per_case.size() == 21);
  for (const auto& [name, n] : per_case) {
    INFO(name);
    CHECK(n >= 8);  // the homogeneous fluid reaches at least phi = 0.6 in every mixture
  }
}

TEST_CASE("fluid chi models against the alpha = 1 reference table", "[chi][reference]") {
  const Claim claim = GENERATE(Claim{"lens", false, false, {{0.5, 0.015}, {0.6, 0.035}, {0.65, 0.05}}},
                               Claim{"jenkins-mancini", true, false, {{0.5, 0.03}, {0.7, 0.04}}},
                               Claim{"henderson", false, true, {{0.5, 0.015}, {0.65, 0.025}}});
  const auto model = make_chi_model(claim.model);
  int checked = 0;
  for (const auto& p : reference_points()) {
    if (claim.additive_only && p.mixture.contact_rule != ContactRule::additive && p.mixture.size_ratio != 1.0) continue;
    if (claim.one_component_only && p.mixture.size_ratio != 1.0) continue;
    double tolerance = -1;
    for (auto [phi_max, tol] : claim.limits)
      if (p.phi <= phi_max + 1e-9) {
        tolerance = tol;
        break;
      }
    // The model's own caveat agrees with its claim: silent where the claim holds, speaking beyond.
    INFO(claim.model << " " << p.name << " phi = " << p.phi << ": caveat '" << model->caveat(p.mixture, p.phi) << "'");
    CHECK(model->caveat(p.mixture, p.phi).empty() == (tolerance >= 0));
    if (tolerance < 0) continue;
    const ContactValues v = model->evaluate(p.mixture, p.phi);
    const double predicted[3] = {v.SS, v.LS, v.LL};
    for (int k = 0; k < 3; ++k) {
      INFO(claim.model << " " << p.name << " phi = " << p.phi << " pair " << k << ": model " << predicted[k]
                       << ", sampler " << p.chi[k] << " +- " << p.error[k]);
      CHECK(std::abs(predicted[k] - p.chi[k]) <= tolerance * p.chi[k] + 3 * p.error[k]);
      ++checked;
    }
  }
  CHECK(checked > 30);
}

TEST_CASE("S1 cell model against held-out sampler runs (alpha = 1, another seed and N)", "[chi][s1]") {
  const Table t = read_table(data_dir() + "/s1_chi/validation.csv");
  const auto model = make_s1_cell_chi();
  const Mixture m = mixture_of(t);
  REQUIRE(t.rows.size() == 10);
  for (const auto& r : t.rows) {
    const ContactValues v = model->evaluate(m, r.at("phi"));
    INFO("phi = " << r.at("phi") << ": LS " << v.LS << " vs " << r.at("chi_LS") << ", LL " << v.LL << " vs "
                  << r.at("chi_LL"));
    CHECK(v.SS == 0.0);
    CHECK(std::abs(v.LS / r.at("chi_LS") - 1) < 0.03);
    CHECK(std::abs(v.LL / r.at("chi_LL") - 1) < 0.03);
  }
}

TEST_CASE("S1 cell model: range, mixture and divergence at close packing", "[chi][s1]") {
  const auto model = make_s1_cell_chi();
  Mixture m;  // q = 0.476, x_S = 0.5
  CHECK_THROWS_AS(model->evaluate(m, 0.83), granmix::ParameterError);
  CHECK_THROWS_AS(model->evaluate(m, s1_close_packing(m).area_fraction), granmix::ParameterError);
  Mixture off = m;
  off.small_fraction = 0.6;
  CHECK_THROWS_WITH(model->evaluate(off, 0.88), Catch::Contains("xs = 0.6") && Catch::Contains("{0.5}"));
  // L-L limits at q = 0.476: chi_LL diverges at phi_cp, chi_LS stays finite.
  const double near = s1_close_packing(m).area_fraction - 1e-6;
  const ContactValues v = model->evaluate(m, near);
  CHECK(v.LL > 1e4);
  CHECK(v.LS < 100);
}

TEST_CASE("default chi models give the temperatures of the sampler's own chi at the seed's parameters", "[chi][seed]") {
  // tests/data/s1_chi/seed_fluid.csv and seed.csv: the sampler at q = 0.476, x_S = 0.5,
  // alpha = 0.94, T_b = 34.175, gamma = 1. The kinetic theory (Eq. 14) fed the sampler's
  // measured chi and fed the default model of the branch must agree within 1 %.
  struct Case {
    std::string file, branch;
    double phi;
  };
  const Case c = GENERATE(Case{"seed_fluid.csv", "fluid", 0.2}, Case{"seed_fluid.csv", "fluid", 0.5},
                          Case{"seed_fluid.csv", "fluid", 0.75}, Case{"seed.csv", "s1", 0.88});
  const Table t = read_table(data_dir() + "/s1_chi/" + c.file);
  REQUIRE(t.alpha == 0.94);
  REQUIRE(t.Tb == 34.175);
  const Mixture m = mixture_of(t);
  const Restitution r = Restitution::uniform(t.alpha);
  const Driving d{DrivingModel::langevin, 1.0, t.Tb};
  const auto row = std::find_if(t.rows.begin(), t.rows.end(), [&](auto& x) { return std::abs(x.at("phi") - c.phi) < 1e-9; });
  REQUIRE(row != t.rows.end());
  const auto measured = make_constant_chi({row->at("chi_SS"), row->at("chi_LS"), row->at("chi_LL")});
  const auto model = make_default_chi(parse_phase(c.branch), m, r);
  const PhaseTemperatures with_measured = phase_temperatures(m, r, d, c.phi, *measured);
  const PhaseTemperatures with_model = phase_temperatures(m, r, d, c.phi, *model);
  INFO(c.branch << " phi = " << c.phi << ": T_S " << with_model.T_S << " vs " << with_measured.T_S << ", T_L "
                << with_model.T_L << " vs " << with_measured.T_L);
  CHECK(std::abs(with_model.T_S / with_measured.T_S - 1) < 0.01);
  CHECK(std::abs(with_model.T_L / with_measured.T_L - 1) < 0.01);
}

TEST_CASE("S1 cell model's inelastic factor against held-out runs at the seed's alpha = 0.94", "[chi][s1]") {
  // Fitted at alpha = 0.97 and 0.85 (Eq. 31b); alpha = 0.94 is not in the fit.
  const Table t = read_table(data_dir() + "/s1_chi/seed.csv");
  const auto model = make_s1_cell_chi(Restitution::uniform(t.alpha));
  for (const auto& r : t.rows) {
    if (r.at("F_S1") < 0.98) continue;  // partly molten (phi = 0.84 at alpha = 0.94)
    const ContactValues v = model->evaluate(mixture_of(t), r.at("phi"));
    INFO("phi = " << r.at("phi"));
    CHECK(std::abs(v.LS / r.at("chi_LS") - 1) < 0.03);
    CHECK(std::abs(v.LL / r.at("chi_LL") - 1) < 0.03);
  }
}

TEST_CASE("chi models name what lies outside their validation", "[chi][caveat]") {
  Mixture seed;  // q = 0.476, x_S = 0.5, sigma_LS = sqrt(q)
  const auto lens = make_chi_model("lens");
  CHECK(lens->caveat(seed, 0.5).empty());
  CHECK_THAT(lens->caveat(seed, 0.8), Catch::Contains("phi > 0.65") && Catch::Contains("25 % at 0.8"));
  Mixture small = seed;
  small.size_ratio = 0.2;
  CHECK_THAT(lens->caveat(small, 0.3), Catch::Contains("q = 0.2 < 0.3"));
  CHECK_THAT(make_chi_model("jenkins-mancini")->caveat(seed, 0.3), Catch::Contains("additive"));
  CHECK_THAT(make_chi_model("henderson")->caveat(seed, 0.3), Catch::Contains("one-component"));
  const auto s1 = make_s1_cell_chi(Restitution::uniform(0.94));
  CHECK(s1->caveat(seed, 0.88).empty());
  Mixture other = seed;
  other.size_ratio = 0.4;
  CHECK_THAT(s1->caveat(other, 0.88), Catch::Contains("q = 0.476 only"));
  CHECK_THAT(make_s1_cell_chi(Restitution::uniform(0.7))->caveat(seed, 0.88), Catch::Contains("alpha = 0.7 < 0.85"));
}
