// The engine's storage (sim-lite/src/engine/records.hpp): cache-line alignment, and
// transparent huge pages for large blocks where the kernel offers them (Linux THP in
// "madvise" or "always" mode), asked for or refused by the process-wide flag.
#include "engine/records.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/testing.hpp"

using granmix::sim::engine::AlignedVector;
using granmix::sim::engine::kHugePage;
using granmix::sim::testing::EngineAccess;

namespace {

// THPeligible of the mapping that holds `address` (/proc/self/smaps), -1 if not found.
int thp_eligible(const void* address) {
  std::ifstream smaps("/proc/self/smaps");
  const auto a = reinterpret_cast<std::uintptr_t>(address);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= a && a < hi;
      continue;
    }
    if (inside && line.rfind("THPeligible:", 0) == 0) return std::stoi(line.substr(12));
  }
  return -1;
}

bool kernel_offers_thp() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(in, modes);
  return !modes.empty() && modes.find("[never]") == std::string::npos;
}

}  // namespace

TEST_CASE("engine storage is cache-line aligned, large blocks 2 MiB aligned", "[sim][records]") {
  AlignedVector<std::uint32_t> small(100);
  CHECK(reinterpret_cast<std::uintptr_t>(small.data()) % 64 == 0);
  AlignedVector<double> large(kHugePage / sizeof(double) + 1);
  CHECK(reinterpret_cast<std::uintptr_t>(large.data()) % kHugePage == 0);
}

TEST_CASE("large engine blocks ask for huge pages when the flag is on, refuse them when off", "[sim][records]") {
  if (!kernel_offers_thp()) {
    WARN("transparent huge pages are off on this kernel: nothing to check");
    return;
  }
  for (bool on : {true, false}) {
    INFO("huge pages " << (on ? "on" : "off"));
    EngineAccess::set_huge_pages(on);
    AlignedVector<double> block(2 * kHugePage / sizeof(double));
    block[0] = 1.0;
    const int eligible = thp_eligible(block.data());
    if (eligible < 0) {
      WARN("no THPeligible line in /proc/self/smaps (an old kernel): nothing to check");
      break;
    }
    CHECK(eligible == (on ? 1 : 0));
  }
  EngineAccess::set_huge_pages(true);
}
