// Tests of theory/src/contact_values.cpp: the chi models and the chi table.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "granmix/theory/contact_values.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"
#include "../support/mutation_fuzzer.hpp"

using namespace granmix::theory;
using granmix::InputError;
using granmix::ParameterError;

namespace {
std::string data_file(const std::string& name) { return std::string(GRANMIX_TEST_DATA_DIR) + "/" + name; }
}  // namespace

TEST_CASE("Henderson's contact value reproduces Henderson's equation of state", "[chi]") {
  // Henderson, Mol. Phys. 30, 971 (1975): Z = (1 + phi^2/8) / (1 - phi)^2, and for
  // disks Z = 1 + 2 phi chi (contact theorem), so chi = (Z - 1) / (2 phi).
  const auto model = make_henderson_chi();
  Mixture m;
  for (double phi : {0.05, 0.2, 0.4, 0.6, 0.7}) {
    const double Z = (1 + phi * phi / 8) / ((1 - phi) * (1 - phi));
    const ContactValues chi = model->evaluate(m, phi);
    CHECK(chi.LL == Approx((Z - 1) / (2 * phi)).epsilon(1e-13));
    CHECK(chi.SS == chi.LL);
  }
}

TEST_CASE("Jenkins-Mancini reduces to Henderson for equal sizes and orders the pairs", "[chi]") {
  const auto jm = make_jenkins_mancini_chi();
  const auto h = make_henderson_chi();
  Mixture mono;
  mono.size_ratio = 1.0;
  mono.small_fraction = 0.37;
  for (double phi : {0.1, 0.5, 0.75}) {
    const ContactValues a = jm->evaluate(mono, phi), b = h->evaluate(mono, phi);
    CHECK(a.SS == Approx(b.LL).epsilon(1e-14));
    CHECK(a.LS == Approx(b.LL).epsilon(1e-14));
    CHECK(a.LL == Approx(b.LL).epsilon(1e-14));
  }
  Mixture m;  // q = 0.476
  const ContactValues c = jm->evaluate(m, 0.5);
  // Larger pairs have larger contact values in an additive mixture.
  CHECK(c.SS < c.LS);
  CHECK(c.LS < c.LL);
  // Dilute limit chi -> 1.
  const ContactValues d = jm->evaluate(m, 1e-9);
  CHECK(d.SS == Approx(1.0).epsilon(1e-8));
  CHECK(d.LL == Approx(1.0).epsilon(1e-8));
}

TEST_CASE("fluid chi models reject phi outside their range", "[chi][errors]") {
  Mixture m;
  for (const char* name : {"henderson", "jenkins-mancini"}) {
    const auto model = make_chi_model(name);
    CHECK_THROWS_WITH(model->evaluate(m, 0.9), Catch::Contains("phi = 0.9") && Catch::Contains("(0, 0.84)"));
    CHECK_THROWS_AS(model->evaluate(m, 0.0), ParameterError);
    CHECK_THROWS_AS(model->evaluate(m, -0.1), ParameterError);
    CHECK_THROWS_AS(model->evaluate(m, std::nan("")), ParameterError);
  }
  CHECK_THROWS_WITH(make_chi_model("carnahan"), Catch::Contains("chi-model = carnahan"));
}

TEST_CASE("constant chi model", "[chi]") {
  const auto model = make_constant_chi({0.0, 2.0, 3.0});
  const ContactValues c = model->evaluate(Mixture{}, 0.88);
  CHECK(c.SS == 0.0);
  CHECK(c.LS == 2.0);
  CHECK(c.LL == 3.0);
  CHECK_THROWS_AS(make_constant_chi({1.0, -1.0, 1.0}), ParameterError);
}

TEST_CASE("chi table: interpolation passes through the nodes and stays in range", "[chi][table]") {
  const auto rows = read_chi_table(data_file("chi_table_two_branches.csv"), "fluid");
  REQUIRE(rows.size() == 4);
  const auto model = make_table_chi(rows, "fluid");
  Mixture m;
  for (const auto& r : rows) {
    const ContactValues c = model->evaluate(m, r.phi);
    CHECK(c.SS == Approx(r.SS).epsilon(1e-14));
    CHECK(c.LS == Approx(r.LS).epsilon(1e-14));
    CHECK(c.LL == Approx(r.LL).epsilon(1e-14));
  }
  // Steffen interpolation is monotone: between two nodes the value stays between them.
  const ContactValues mid = model->evaluate(m, 0.45);
  CHECK(mid.LL > rows[1].LL);
  CHECK(mid.LL < rows[2].LL);
  CHECK_THROWS_WITH(model->evaluate(m, 0.75), Catch::Contains("phi = 0.75") && Catch::Contains("[0.1, 0.7]"));
  // The s1 branch of the same file has chi_SS = 0.
  const auto s1 = read_chi_table(data_file("chi_table_two_branches.csv"), "s1");
  REQUIRE(s1.size() == 3);
  CHECK(s1[0].SS == 0.0);
}

TEST_CASE("malformed chi tables are rejected with the file, line and column", "[chi][table][errors]") {
  const std::string two = data_file("chi_table_two_branches.csv");
  CHECK_THROWS_WITH(read_chi_table(two), Catch::Contains("several branches") && Catch::Contains("--branch"));
  CHECK_THROWS_WITH(read_chi_table(two, "hex"), Catch::Contains("no rows with branch 'hex'"));
  CHECK_THROWS_WITH(read_chi_table(data_file("chi_table_missing_column.csv")),
                    Catch::Contains("missing column 'chi_LS'"));
  CHECK_THROWS_WITH(read_chi_table(data_file("chi_table_not_a_number.csv")),
                    Catch::Contains(":3:") && Catch::Contains("column 'chi_LL'") && Catch::Contains("'abc'"));
  CHECK_THROWS_WITH(read_chi_table(data_file("chi_table_negative.csv")),
                    Catch::Contains("chi_SS") && Catch::Contains("negative"));
  CHECK_THROWS_WITH(read_chi_table(data_file("does_not_exist.csv")), Catch::Contains("cannot open"));
  CHECK_THROWS_WITH(make_table_chi({}), Catch::Contains("no rows"));
  // One row (one `granmix sample`): valid at exactly its phi.
  const auto one = make_table_chi({{0.8, 5.0, 11.0, 12.0}});
  CHECK(one->evaluate(Mixture{}, 0.8).LS == 11.0);
  CHECK_THROWS_WITH(one->evaluate(Mixture{}, 0.81), Catch::Contains("[0.8, 0.8]"));
  CHECK(table_area_fractions(*one) == std::vector<double>{0.8});
  CHECK_THROWS_WITH(make_table_chi({{0.1, 1, 1, 1}, {0.1, 2, 2, 2}}), Catch::Contains("appears twice"));
}

TEST_CASE("mutated chi tables are read or refused, never a crash", "[chi][table][fuzz]") {
  // tests/support/mutation_fuzzer.hpp over a valid two-branch table: every mutation is read
  // (and the table model built from it evaluates finite chi inside its range) or refused with
  // an InputError / ParameterError naming what is wrong.
  const std::string valid = granmix::read_file(data_file("chi_table_two_branches.csv"));
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("granmix_chi_fuzz_" + std::to_string(::getpid()) + ".csv")).string();
  granmix::testing::MutationFuzzer fuzzer(2024);
  const int cases = granmix::testing::fuzz_cases(1000);
  int refused = 0, read = 0;
  for (int k = 0; k < cases; ++k) {
    std::ofstream(path) << fuzzer.mutate(valid, k);
    try {
      const auto rows = read_chi_table(path, "fluid");
      const auto model = make_table_chi(rows);
      for (const auto& r : rows) {
        const auto chi = model->evaluate(Mixture{}, r.phi);
        CHECK((std::isfinite(chi.SS) && std::isfinite(chi.LS) && std::isfinite(chi.LL)));
      }
      ++read;
    } catch (const granmix::InputError&) {
      ++refused;
    } catch (const granmix::ParameterError&) {
      ++refused;
    }
  }
  std::remove(path.c_str());
  CHECK(refused > 0);
  CHECK(read > 0);
}

TEST_CASE("chi tables: S1 rows whose crystal melted are left out, and named", "[chi][table]") {
  // A scan's S1 start below the crystal's stability melts: F_S1 ~ 0 and fluid-like chi_SS > 0.
  const std::string path = (std::filesystem::temp_directory_path() / "granmix_melted_s1.csv").string();
  {
    std::ofstream out(path);
    out << "branch,phi,chi_SS,chi_LS,chi_LL,F_S1\n"
        << "fluid,0.5,2.2,2.8,2.9,0.01\n"
        << "s1,0.5,2.1,2.7,2.8,0.003\n"  // melted
        << "s1,0.86,0,8.1,9.2,0.99\n"
        << "s1,0.9,0,12.5,15.0,0.995\n";
  }
  std::vector<double> melted;
  const auto s1 = read_chi_table(path, "s1", &melted);
  REQUIRE(s1.size() == 2);
  CHECK(s1[0].phi == 0.86);
  CHECK(melted == std::vector<double>{0.5});
  CHECK(read_chi_table(path, "fluid").size() == 1);  // fluid rows keep any F_S1
  {
    std::ofstream out(path);
    out << "branch,phi,chi_SS,chi_LS,chi_LL,F_S1\ns1,0.5,2.1,2.7,2.8,0.003\n";
  }
  CHECK_THROWS_WITH(read_chi_table(path, "s1"), Catch::Contains("every s1 row melted") && Catch::Contains("phi = 0.5"));
  std::filesystem::remove(path);
}
