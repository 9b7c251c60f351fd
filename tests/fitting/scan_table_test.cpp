// Tests of fitting/src/scan_table.cpp: every bad-table case names column and row.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "granmix/fitting/scan_table.hpp"
#include "granmix/core/errors.hpp"
#include "../support/mutation_fuzzer.hpp"

using namespace granmix::fitting;

namespace {
std::string write(const std::string& name, const std::string& text) {
  std::ofstream(name) << text;
  return name;
}
}  // namespace

TEST_CASE("scan tables: branches, values and the documented errors", "[fitting][table]") {
  const auto path = write("granmix_table_test.csv",
                          "# comment\nbranch,phi,T_S,T_S_err\nfluid,0.1,20,0.1\nfluid,0.2,nan,0.1\ns1,0.86,6,-0.2\ns1,0.88,5,0\n");
  const ScanTable t = ScanTable::read(path);
  CHECK(t.rows("fluid").size() == 2);
  CHECK(t.rows("s1").size() == 2);
  CHECK(t.rows().size() == 4);
  const auto f = t.rows("fluid");
  CHECK(t.value(f[0], "T_S") == 20);
  CHECK_THROWS_WITH(t.value(f[1], "T_S"), Catch::Contains("granmix_table_test.csv:4: column 'T_S' is not a finite number"));
  const auto s = t.rows("s1");
  CHECK_THROWS_WITH(t.value(s[0], "T_S_err"), Catch::Contains(":5: column 'T_S_err' = -0.2 is a negative error"));
  CHECK_THROWS_WITH(t.value(s[1], "T_S_err"), Catch::Contains("zero error"));
  CHECK(t.value(s[1], "T_S_err", true) == 0.0);
  CHECK_THROWS_WITH(t.require_columns({"phi", "chi_LS"}), Catch::Contains("missing column 'chi_LS'"));
  CHECK_THROWS_WITH(ScanTable::read("no_such_table.csv"), Catch::Contains("cannot open"));
  std::remove(path.c_str());
}

TEST_CASE("mutated scan tables are read or refused, never a crash", "[fitting][table][fuzz]") {
  // tests/support/mutation_fuzzer.hpp over a valid table: every mutation is read (every value
  // either finite or refused by value() naming column and row) or refused as a whole.
  const std::string valid =
      "# granmix-chi-table 2 {\"model\": {}}\nbranch,phi,T_S,T_S_err,chi_LL,chi_LL_err\n"
      "fluid,0.1,20.5,0.1,1.2,0.01\nfluid,0.2,19.25,0.1,1.5,0.01\ns1,0.86,6.125,0.2,9.5,0.1\ns1,0.88,5.5,0.2,12.25,0.1\n";
  const std::string path = "granmix_table_fuzz.csv";
  granmix::testing::MutationFuzzer fuzzer(99);
  const int cases = granmix::testing::fuzz_cases(1000);
  int refused = 0, values = 0;
  for (int k = 0; k < cases; ++k) {
    write(path, fuzzer.mutate(valid, k));
    try {
      const ScanTable t = ScanTable::read(path);
      for (const auto& branch : {"", "fluid", "s1"})
        for (const auto& row : t.rows(branch))
          for (const auto& column : {"phi", "T_S", "T_S_err", "chi_LL", "chi_LL_err"}) {
            if (!t.has_column(column)) continue;
            try {
              const double v = t.value(row, column);  // outside CHECK, which would catch the refusal
              CHECK(std::isfinite(v));
              ++values;
            } catch (const granmix::InputError&) {
            }
          }
    } catch (const granmix::InputError&) {
      ++refused;
    }
  }
  std::remove(path.c_str());
  CHECK(refused > 0);
  CHECK(values > 0);
}
