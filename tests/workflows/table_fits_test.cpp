// Tests of workflows/src/table_fits.cpp: rows per branch (melted S1 left out), column
// maps, and coexistence temperatures that never extrapolate a fit past its data.
#include <catch2/catch.hpp>

#include <cmath>

#include "granmix/core/errors.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/workflows/table_fits.hpp"

using namespace granmix;
using namespace granmix::workflows;

namespace {
fitting::TableRow row(int line, const std::string& branch, std::map<std::string, double> values) {
  fitting::TableRow r;
  r.line = line, r.branch = branch, r.values = std::move(values);
  return r;
}
}  // namespace

TEST_CASE("column maps rename, and refuse malformed entries", "[table_fits]") {
  const ColumnMap col({"T_S=Tsmall", "phi=packing"});
  CHECK(col("T_S") == "Tsmall");
  CHECK(col("phi") == "packing");
  CHECK(col("T_L") == "T_L");
  CHECK_THROWS_WITH(ColumnMap({"T_S"}), Catch::Contains("map = T_S"));
  CHECK_THROWS_WITH(ColumnMap({"branch=phase"}), Catch::Contains("map = branch=phase"));
}

TEST_CASE("S1 rows whose crystal melted are left out of the S1 rows, and said so", "[table_fits]") {
  const auto t = fitting::ScanTable::from_rows(
      "mem.csv", {"branch", "phi", "F_S1"},
      {row(2, "s1", {{"phi", 0.5}, {"F_S1", 0.02}}), row(3, "s1", {{"phi", 0.88}, {"F_S1", 0.97}}),
       row(4, "fluid", {{"phi", 0.5}, {"F_S1", 0.0}})});
  const BranchRows s1 = branch_rows(t, "s1");
  REQUIRE(s1.rows.size() == 1);
  CHECK(s1.rows[0].line == 3);
  REQUIRE(s1.melted_phi.size() == 1);
  CHECK(s1.melted_phi[0] == 0.5);
  CHECK(branch_rows(t, "fluid").rows.size() == 1);  // F_S1 ~ 0 is what a fluid is
}

TEST_CASE("chi values that are not contact values are refused with file and line", "[table_fits]") {
  const auto t = fitting::ScanTable::from_rows(
      "mem.csv", {"phi", "chi_SS", "chi_SS_err", "chi_LS", "chi_LS_err", "chi_LL", "chi_LL_err"},
      {row(7, "", {{"phi", 0.5}, {"chi_SS", 1e300}, {"chi_SS_err", 1}, {"chi_LS", 1}, {"chi_LS_err", 1}, {"chi_LL", 1},
                   {"chi_LL_err", 1}})});
  CHECK_THROWS_WITH(chi_points(t, t.rows()), Catch::Contains("mem.csv:7: column 'chi_SS'"));
}

TEST_CASE("coexistence outside the data uses the theory's own chi model, not the fit", "[table_fits]") {
  const theory::Mixture mixture;
  const auto restitution = theory::Restitution::uniform(0.94);
  const theory::Driving driving{theory::DrivingModel::langevin, 1.0, 34.175};
  // No curves at all: both phases from the default models (second method: phase_temperatures).
  const TableCoexistence c = coexistence_from_curves({}, 0.8125, 0.857, mixture, restitution, driving);
  CHECK_FALSE(c.liquid.from_fit);
  CHECK_FALSE(c.crystal.from_fit);
  const auto fluid = theory::make_default_chi(theory::Phase::fluid, mixture, restitution);
  const auto s1 = theory::make_default_chi(theory::Phase::s1, mixture, restitution);
  CHECK(c.liquid.T == Approx(theory::phase_temperatures(mixture, restitution, driving, 0.8125, *fluid).T).epsilon(1e-12));
  CHECK(c.crystal.T == Approx(theory::phase_temperatures(mixture, restitution, driving, 0.857, *s1).T).epsilon(1e-12));
  CHECK(c.difference == Approx(c.crystal.T - c.liquid.T).epsilon(1e-14));
  CHECK(c.hotter == theory::hotter_phase(c.difference, c.difference_err));
  CHECK(c.liquid.reason.find("no fitted fluid branch (a fit needs at least 3 rows") != std::string::npos);
  CHECK_THROWS_WITH(coexistence_from_curves({}, 0.9, 0.8, mixture, restitution, driving), Catch::Contains("coexistence = 0.9,0.8"));
}
