// Tests of core/src/csv.cpp: the one CSV dialect (header, '#' comments, trimmed fields).
#include <catch2/catch.hpp>

#include "granmix/core/csv.hpp"
#include "granmix/core/errors.hpp"

using namespace granmix;

TEST_CASE("a table with a provenance line, comments and blank lines", "[csv]") {
  const std::string text =
      "# granmix-chi-table 2 {}\n"
      "# a comment\n"
      "branch, phi ,chi_SS\r\n"
      "\n"
      "fluid,0.5,  2.25\n"
      "# a comment between rows is skipped\n"
      "s1,0.88,0\n";
  const CsvTable t = CsvTable::parse(text, "mem.csv");
  REQUIRE(t.columns() == std::vector<std::string>{"branch", "phi", "chi_SS"});
  CHECK(t.header_line() == 3);
  REQUIRE(t.preamble().size() == 2);
  CHECK(t.preamble()[0].text == "# granmix-chi-table 2 {}");
  REQUIRE(t.rows().size() == 2);
  CHECK(t.rows()[0].line == 5);
  CHECK(t.rows()[1].line == 7);
  CHECK(t.number(t.rows()[0], *t.column("chi_SS")) == 2.25);
  CHECK(t.rows()[1].fields[0] == "s1");
  CHECK_FALSE(t.column("chi_LL").has_value());
}

TEST_CASE("bad tables name the file, the line and the column", "[csv][errors]") {
  CHECK_THROWS_WITH(CsvTable::parse("# only a comment\n", "a.csv", "chi table"), "a.csv: empty chi table (no CSV header)");
  CHECK_THROWS_WITH(CsvTable::parse("phi,chi\n0.1,1\n0.2\n", "b.csv"), "b.csv:3: expected 2 fields, found 1");
  const CsvTable t = CsvTable::parse("phi,chi\n0.1,abc\n0.2,nan\n0.3,\n", "c.csv");
  CHECK_THROWS_WITH(t.number(t.rows()[0], 1), "c.csv:2: column 'chi' holds 'abc', not a finite number");
  CHECK_THROWS_WITH(t.number(t.rows()[1], 1), Catch::Contains("c.csv:3: column 'chi'"));
  CHECK_THROWS_WITH(t.number(t.rows()[2], 1), Catch::Contains("c.csv:4: column 'chi' holds ''"));
  CHECK_THROWS_AS(CsvTable::read("/nonexistent/granmix.csv"), InputError);
}

TEST_CASE("csv_line and split_csv_line are inverse for granmix's fields", "[csv]") {
  const std::vector<std::string> fields{"fluid", "0.5", "", "1e-3"};
  const std::string line = csv_line(fields);
  CHECK(line == "fluid,0.5,,1e-3\n");
  CHECK(split_csv_line(line.substr(0, line.size() - 1)) == fields);
  CHECK(split_csv_line("a,b,") == std::vector<std::string>{"a", "b", ""});
  CHECK(parse_number("0x10") == 16.0);  // strtod's own reading: hex floats are numbers
  CHECK_FALSE(parse_number("1.5abc").has_value());
  CHECK_FALSE(parse_number("").has_value());
}
