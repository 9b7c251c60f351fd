// Tests of workflows/src/scan.cpp: the grid, determinism over threads, resume.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>

#include "granmix/core/errors.hpp"
#include "granmix/workflows/chi_table.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/workflows/scan.hpp"

using namespace granmix;
using namespace granmix::workflows;
namespace fs = std::filesystem;

namespace {
ScanSetup tiny_setup() {
  ScanSetup s;
  s.model.alpha = {0.9, 0.9, 0.9};
  s.model.bath_temperature = 1.0;
  s.start.N = 64;
  s.start.temperature = 1.0;
  s.sampling.equilibrate = 0.5;
  s.sampling.time = 1.0;
  s.sampling.sample_interval = 0.1;
  s.sampling.blocks = 2;
  s.seed = 11;
  s.identity = R"({"test": "tiny"})";
  return s;
}
}  // namespace

TEST_CASE("the scan grid: fluid points first, then S1, indices in order", "[scan]") {
  const auto points = scan_points({0.3, 0.5}, "both");
  REQUIRE(points.size() == 4);
  CHECK(points[0].branch == "fluid");
  CHECK(points[3].branch == "s1");
  for (std::size_t k = 0; k < points.size(); ++k) CHECK(points[k].index == k);
  CHECK(scan_points({0.3}, "s1").size() == 1);
  CHECK_THROWS_WITH(scan_points({0.3}, "glass"), Catch::Contains("branch = glass"));
  CHECK_THROWS_AS(scan_points({}, "fluid"), ParameterError);
  // A phi twice would give a table predict refuses ("appears twice"): refused here, before any run.
  CHECK_THROWS_WITH(scan_points({0.5, 0.3, 0.5}, "fluid"), Catch::Contains("phi = 0.5") && Catch::Contains("each once"));
}

TEST_CASE("auto and both place each phi where its start exists: no fluid start above 0.82", "[scan]") {
  // The main job's nine phi: fluid 0.05-0.8, S1 0.86-0.9 (scripts/main-job.sh).
  const std::vector<double> nine = {0.05, 0.2, 0.4, 0.6, 0.75, 0.8, 0.86, 0.88, 0.9};
  const auto plan = scan_points(nine, "auto");
  REQUIRE(plan.size() == nine.size());  // each phi once
  for (std::size_t k = 0; k < plan.size(); ++k) {
    CHECK(plan[k].index == k);
    CHECK(plan[k].phi == nine[k]);
    CHECK(plan[k].branch == (nine[k] <= granmix::sim::kMaxFluidStartAreaFraction ? "fluid" : "s1"));
  }
  std::vector<double> skipped;
  const auto both = scan_points({0.5, 0.82, 0.86}, "both", &skipped);
  REQUIRE(both.size() == 5);  // fluid 0.5, 0.82; S1 0.5, 0.82, 0.86
  CHECK(both[1].branch == "fluid");
  CHECK(both[1].phi == 0.82);
  CHECK(both[2].branch == "s1");
  CHECK(skipped == std::vector<double>{0.86});
  // An explicit fluid request keeps every phi (the point above 0.82 fails with the start's message).
  CHECK(scan_points({0.86}, "fluid").size() == 1);
  // Every point auto plans has a start: none fails for want of one (a tiny run of two of them).
  const ScanSetup setup = tiny_setup();
  const auto summary = run_scan(setup, scan_points({0.3, 0.86}, "auto"), {});
  CHECK(summary.failed == 0);
}

TEST_CASE("a scan's rows do not depend on the thread count, and a rerun resumes them", "[scan]") {
  const ScanSetup setup = tiny_setup();
  const auto points = scan_points({0.3, 0.6}, "fluid");
  ScanOptions serial;
  serial.jobs = 1;
  const ScanSummary one = run_scan(setup, points, serial);
  REQUIRE(one.failed == 0);
  CHECK(one.ran == 2);
  // Each point is its own seeded run: the same row from run_scan_point alone (bit for bit).
  CHECK(run_scan_point(setup, points[1]).row == one.results[1].row);
  ScanOptions parallel;
  parallel.jobs = 2;
  parallel.work_dir = (fs::temp_directory_path() / ("granmix_scan_test_" + std::to_string(::getpid()))).string();
  fs::remove_all(parallel.work_dir);
  const ScanSummary two = run_scan(setup, points, parallel);
  for (int k = 0; k < 2; ++k) CHECK(two.results[k].row == one.results[k].row);
  // Rerun: everything from the store, nothing run.
  const ScanSummary again = run_scan(setup, points, parallel);
  CHECK(again.ran == 0);
  CHECK(again.skipped == 2);
  for (int k = 0; k < 2; ++k) {
    CHECK(again.results[k].resumed);
    CHECK(again.results[k].row == one.results[k].row);
  }
  // Other physics with the same store is refused before anything runs.
  ScanSetup other = setup;
  other.model.alpha = {0.8, 0.8, 0.8};
  other.identity = R"({"test": "other"})";
  CHECK_THROWS_WITH(run_scan(other, points, parallel), Catch::Contains("different scan"));
  // A row has every chi-table column.
  const auto fields = std::count(one.results[0].row.begin(), one.results[0].row.end(), ',') + 1;
  CHECK(static_cast<std::size_t>(fields) == chi_table_columns().size());
}

TEST_CASE("a failed point is reported, the others go on", "[scan]") {
  ScanSetup setup = tiny_setup();
  const auto points = scan_points({0.3, 0.95}, "fluid");  // 0.95: no fluid start can be placed
  ScanOptions o;
  std::size_t reported = 0;
  o.on_failure = [&](const ScanPoint& p, const ScanPointResult& r) {
    CHECK(p.phi == 0.95);
    CHECK_FALSE(r.message.empty());
    ++reported;
  };
  const ScanSummary s = run_scan(setup, points, o);
  CHECK(s.failed == 1);
  CHECK(reported == 1);
  CHECK(s.results[0].ok);
  CHECK_FALSE(s.results[1].ok);
}
