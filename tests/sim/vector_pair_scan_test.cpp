// The vector pair test (sim-lite/src/engine/vector_pair_scan.hpp) against the scalar kernel
// it must reproduce bit for bit (engine/pair_kernel.hpp, as Engine::collect_hits applies it):
// random neighbours in every image and species, lists of every length around the four-lane
// step, garbage past a list's end, round-off overlaps, pairs at rest, finite and infinite bounds.
#include "engine/vector_pair_scan.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "engine/pair_kernel.hpp"
#include "engine/records.hpp"

namespace engine = granmix::sim::engine;

namespace {

struct Hits {
  std::vector<double> c, b, disc;
  std::vector<std::uint32_t> entry;
};

// The scalar first pass, written from the kernel's functions as Engine::collect_hits uses them.
Hits scalar_hits(const std::uint32_t* entries, int n, const engine::Hot* H, const double* image_x, const double* image_y,
                 double xi, double yi, double pvx, double pvy, double d_now, const double* contact2, double bound) {
  Hits out;
  for (int k = 0; k < n; ++k) {
    const std::uint32_t e = entries[k];
    const int code = engine::entry_image(e);
    const engine::Hot& q = engine::entry_record(H, e);
    const double dx = q.x + q.vx * d_now + (image_x[code] - xi), dy = q.y + q.vy * d_now + (image_y[code] - yi);
    const engine::FixedPair p = engine::fixed_pair(dx, dy, q.vx - pvx, q.vy - pvy, contact2[engine::entry_species(e)]);
    if (!engine::may_collide_before(p, bound)) continue;
    out.c.push_back(p.c);
    out.b.push_back(p.b);
    out.disc.push_back(p.disc);
    out.entry.push_back(e);
  }
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("the vector pair test finds the scalar kernel's hits bit for bit", "[sim][pair-scan]") {
  if (!engine::vector_scan_available()) {
    WARN("this processor has no AVX2: the engine uses the scalar pass, nothing to compare");
    return;
  }
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double Lx = 9.5, Ly = 8.25;
  double image_x[16]{}, image_y[16]{};
  for (int code = 0; code < 9; ++code) image_x[code] = (code % 3 - 1) * Lx, image_y[code] = (code / 3 - 1) * Ly;
  const int N = 40;
  engine::AlignedVector<engine::Hot> H(N);
  int total_hits = 0, total_misses = 0, overlaps = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    // A particle at (xi, yi) and neighbours within ~2 diameters, some at a round-off overlap,
    // some moving exactly with it (b = 0, disc = 0: never a hit).
    const double xi = 4.0 + U(rng), yi = 4.0 + U(rng), pvx = U(rng), pvy = U(rng);
    const double d_now = trial % 3 == 0 ? 0.0 : 0.05 * (1.0 + U(rng));
    const double contact2[2] = {0.5 + 0.1 * U(rng), 1.0 + 0.1 * U(rng)};
    const int n = trial % 11;  // 0 .. 10: every length around the four-lane step
    std::vector<std::uint32_t> list(n + engine::kVectorScanSlack);
    for (int k = 0; k < n; ++k) {
      const int j = static_cast<int>(rng() % N);
      const int code = static_cast<int>(rng() % 9), species = static_cast<int>(rng() % 2);
      const double r = std::sqrt(contact2[species]) * (trial % 7 == 0 ? 1.0 - 1e-13 : 1.0 + 0.6 * std::abs(U(rng)));
      const double angle = 3.14159 * U(rng);
      engine::Hot& q = H[j];
      q.vx = trial % 5 == 0 ? pvx : U(rng);
      q.vy = trial % 5 == 0 ? pvy : U(rng);
      // So that q is at xi + r (cos, sin) now in the image `code`.
      q.x = xi + r * std::cos(angle) - image_x[code] - q.vx * d_now;
      q.y = yi + r * std::sin(angle) - image_y[code] - q.vy * d_now;
      list[k] = engine::list_entry(j, code, species);
    }
    for (int k = n; k < n + engine::kVectorScanSlack; ++k) list[k] = static_cast<std::uint32_t>(rng() % (32u * N));  // garbage
    const double bound = trial % 2 == 0 ? std::numeric_limits<double>::infinity() : 0.3 * std::abs(U(rng));
    const Hits want = scalar_hits(list.data(), n, H.data(), image_x, image_y, xi, yi, pvx, pvy, d_now, contact2, bound);
    std::vector<double> c(n + engine::kVectorScanSlack), b(c.size()), disc(c.size());
    std::vector<std::uint32_t> entry(c.size());
    const int hits = engine::collect_hits_vector(list.data(), n, H.data(), image_x, image_y, xi, yi, pvx, pvy, d_now,
                                                 contact2, bound, c.data(), b.data(), disc.data(), entry.data());
    INFO("trial " << trial << ", n = " << n);
    REQUIRE(hits == static_cast<int>(want.c.size()));
    for (int h = 0; h < hits; ++h) {
      CHECK(same_bits(c[h], want.c[h]));
      CHECK(same_bits(b[h], want.b[h]));
      CHECK(same_bits(disc[h], want.disc[h]));
      CHECK(entry[h] == want.entry[h]);
      overlaps += want.c[h] <= 0.0;
    }
    total_hits += hits;
    total_misses += n - hits;
  }
  // Both outcomes, and overlaps, were exercised.
  CHECK(total_hits > 1000);
  CHECK(total_misses > 1000);
  CHECK(overlaps > 10);
}
