// Tests of workflows/src/point_store.cpp: the one resume store.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "granmix/core/errors.hpp"
#include "granmix/workflows/point_store.hpp"
#include "../support/mutation_fuzzer.hpp"

using granmix::workflows::PointStore;
namespace fs = std::filesystem;

namespace {
std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granmix_point_store_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  return dir.string();
}
}  // namespace

TEST_CASE("a saved point is found again under its key, and only under it", "[point_store]") {
  const PointStore store(scratch("roundtrip"), "the test store", true);
  const std::string key = R"({"phi": 0.5, "seed": 3})";
  CHECK_FALSE(store.finished(0, key).has_value());  // nothing saved yet
  store.save(0, key, {true, R"({"row": "fluid,0.5,1\n"})", ""});
  const auto e = store.finished(0, R"({"seed": 3, "phi": 0.5})");  // same JSON, other key order
  REQUIRE(e.has_value());
  CHECK(e->payload == R"({"row":"fluid,0.5,1\n"})");
  // Another run's point in this directory is refused, never mixed in.
  CHECK_THROWS_WITH(store.finished(0, R"({"phi": 0.5, "seed": 4})"), Catch::Contains("different scan"));
  // A failed point runs again.
  store.save(1, key, {false, "", "overlap"});
  CHECK_FALSE(store.finished(1, key).has_value());
}

TEST_CASE("files that are not point files are refused, and a granmix 0.1 point file runs again", "[point_store]") {
  const PointStore store(scratch("foreign"), "the test store", false);
  { std::ofstream(store.file(0)) << "not json"; }
  CHECK_THROWS_AS(store.finished(0, "{}"), granmix::InputError);
  { std::ofstream(store.file(1)) << R"({"something": "else"})"; }
  CHECK_THROWS_WITH(store.finished(1, "{}"), Catch::Contains("not a granmix point file"));
  { std::ofstream(store.file(2)) << R"({"parameters": {}, "ok": true, "row": "fluid,0.5\n"})"; }
  CHECK_FALSE(store.finished(2, "{}").has_value());
}

TEST_CASE("one process per store: a second lock is refused", "[point_store]") {
  const std::string dir = scratch("locked");
  const PointStore first(dir, "the test store", true);
  CHECK_THROWS_WITH(PointStore(dir, "the test store", true), Catch::Contains("the test store is in use"));
  CHECK_NOTHROW(PointStore(dir, "the test store", false));  // other MPI ranks do not lock
}

TEST_CASE("mutated point files are refused or run again, never a crash or another run's row", "[point_store][fuzz]") {
  // tests/support/mutation_fuzzer.hpp over a valid point file: a mutation is found again only
  // if it still carries this scan's key (then its payload is valid JSON); otherwise it is
  // refused with an InputError or runs again.
  const PointStore store(scratch("fuzz"), "the test store", false);
  const std::string key = R"({"phi": 0.5, "seed": 3, "N": 1000})";
  store.save(0, key, {true, R"({"row": "fluid,0.5,1.25,0.01\n", "T_S": 20.5})", ""});
  std::string valid;
  { std::ifstream in(store.file(0)); valid.assign(std::istreambuf_iterator<char>(in), {}); }
  granmix::testing::MutationFuzzer fuzzer(31);
  const int cases = granmix::testing::fuzz_cases(1000);
  int refused = 0, found = 0;
  for (int k = 0; k < cases; ++k) {
    { std::ofstream(store.file(0)) << fuzzer.mutate(valid, k); }
    try {
      const auto e = store.finished(0, key);
      if (e) {
        ++found;
        CHECK(e->ok);
        CHECK_FALSE(e->payload.empty());
      }
    } catch (const granmix::InputError&) {
      ++refused;
    }
  }
  CHECK(refused > 0);
  CHECK(found > 0);
}
