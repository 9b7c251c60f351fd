// Tests of workflows/src/coexistence.cpp: the summary is the replicas' own average, the
// hotter-phase rule is theory's, bad options are refused before anything runs.
#include <catch2/catch.hpp>

#include <cmath>

#include "granmix/core/errors.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/workflows/coexistence.hpp"

using namespace granmix;
using namespace granmix::workflows;

TEST_CASE("coexistence options are checked before any replica runs", "[coexistence]") {
  CoexistenceOptions o;
  o.replicas = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("replicas = 0"));
  o = {};
  o.q4_liquid = 0.99;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("q4-liquid = 0.99"));
  CHECK_THROWS_AS(coexistence_scan_points({1.5}, {1.0}), ParameterError);
  const auto grid = coexistence_scan_points({0.9}, {1.0, 2.0});
  REQUIRE(grid.size() == 4);  // alpha = 1 added as the equilibrium reference
  CHECK(grid[1].alpha == 1.0);
  CHECK(grid[3].Tb == 2.0);
}

TEST_CASE("a small coexistence run: averages are those of its replicas", "[coexistence]") {
  sim::ModelParameters model;
  model.alpha = {0.9, 0.9, 0.9};
  model.bath_temperature = 1.0;
  sim::SampleOptions sampling;
  sampling.equilibrate = 2;
  sampling.time = 2;
  sampling.sample_interval = 0.2;
  sampling.blocks = 2;
  sampling.profile_bin = 2.2;
  CoexistenceOptions o;
  o.N = 400, o.aspect = 3, o.phi = 0.8, o.replicas = 2, o.jobs = 2;
  const CoexistenceSummary s = run_coexistence(model, sampling, o, 5);
  REQUIRE(s.replicas.size() == 2);
  CHECK(s.replicas[0].seed == 5);
  CHECK(s.replicas[1].seed == 6);
  for (const auto& r : s.replicas) CHECK(r.error == "");
  std::vector<double> diffs;
  for (const auto& r : s.replicas)
    if (r.error.empty() && r.outcome == "coexistence") diffs.push_back(r.crystal.T - r.liquid.T);
  if (!diffs.empty()) {
    REQUIRE(s.T_crystal_minus_liquid.has_value());
    double mean = 0;
    for (double d : diffs) mean += d / diffs.size();
    CHECK(s.T_crystal_minus_liquid->value.mean == Approx(mean).epsilon(1e-12));
    CHECK(s.T_crystal_minus_liquid->replicas == diffs.size());
  }
  if (diffs.size() > 1)
    CHECK(s.hotter == theory::hotter_phase(s.T_crystal_minus_liquid->value.mean, s.T_crystal_minus_liquid->value.error));
  CHECK(s.to_json().find("\"replicas\"") != std::string::npos);
  CHECK_FALSE(s.BriefReport().empty());
}
