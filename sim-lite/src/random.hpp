#pragma once
// Counter-based random numbers (Random123 Philox4x64): a value depends only on
// (seed, stream, particle id, index), so a restart needs no generator state.
#include <Random123/boxmuller.hpp>
#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <cstdint>

namespace granmix::sim::detail {

enum class Stream : std::uint64_t { bath_phase = 1, bath_kick = 2, initial_velocity = 3, placement = 4 };

struct RandomQuad {
  std::uint64_t v[4];
};

inline RandomQuad philox(std::uint64_t seed, Stream stream, std::uint64_t a, std::uint64_t b) {
  r123::Philox4x64 gen;
  const r123::Philox4x64::ctr_type ctr = {{a, b, static_cast<std::uint64_t>(stream), 0}};
  const r123::Philox4x64::key_type key = {{seed, 0x6772616e6d6978ULL /* "granmix" */}};
  const auto r = gen(ctr, key);
  return {{r[0], r[1], r[2], r[3]}};
}

// Uniform in (0, 1].
inline double uniform01(std::uint64_t bits) { return r123::u01<double>(bits); }

// Two independent standard normals from two 64-bit words (Box-Muller).
inline void two_normals(std::uint64_t a, std::uint64_t b, double& n1, double& n2) {
  const r123::double2 g = r123::boxmuller(a, b);
  n1 = g.x;
  n2 = g.y;
}

}  // namespace granmix::sim::detail
