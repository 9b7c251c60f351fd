#pragma once
// Counter-based random numbers (Random123 Philox4x64): a value depends only on
// (seed, stream, particle id, index), so a restart needs no generator state.
#include <Random123/boxmuller.hpp>
#include <Random123/philox.h>
#include <Random123/uniform.hpp>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <cstdint>

namespace granmix::sim::detail {

enum class Stream : std::uint64_t {
  bath_phase = 1,
  bath_kick = 2,
  initial_velocity = 3,
  placement = 4,
  dsmc_initial = 5,
  dsmc_bath = 6,
  dsmc_collision = 7,
};

struct RandomQuad {
  std::uint64_t v[4];
};

// `block` numbers further outputs of the same (stream, a, b).
inline RandomQuad philox(std::uint64_t seed, Stream stream, std::uint64_t a, std::uint64_t b, std::uint64_t block = 0) {
  r123::Philox4x64 gen;
  const r123::Philox4x64::ctr_type ctr = {{a, b, static_cast<std::uint64_t>(stream), block}};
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

// Standard normals drawn by GSL's ziggurat (gsl_ran_gaussian_ziggurat, Marsaglia and
// Tsang 2000) from the Philox words of one counter (seed, stream, a, b), read as a
// 32-bit gsl_rng: as reproducible as the counter, and several times cheaper than
// Box-Muller, whose logarithm and sine dominated a bath kick (docs/sampler.md §3).
class CounterNormals {
 public:
  CounterNormals(std::uint64_t seed, Stream stream, std::uint64_t a, std::uint64_t b)
      : state_{seed, stream, a, b, 0, kWords, {}}, rng_{&kType, &state_} {}
  CounterNormals(const CounterNormals&) = delete;  // rng_ points into this object
  CounterNormals& operator=(const CounterNormals&) = delete;

  double next() { return gsl_ran_gaussian_ziggurat(&rng_, 1.0); }

 private:
  static constexpr int kWords = 8;  // 32-bit words per Philox4x64 output
  struct State {
    std::uint64_t seed;
    Stream stream;
    std::uint64_t a, b, block;
    int used;
    std::uint32_t words[kWords];
  };
  static unsigned long get(void* raw) {
    auto& s = *static_cast<State*>(raw);
    if (s.used == kWords) {
      const RandomQuad q = philox(s.seed, s.stream, s.a, s.b, s.block++);
      for (int k = 0; k < 4; ++k) {
        s.words[2 * k] = static_cast<std::uint32_t>(q.v[k]);
        s.words[2 * k + 1] = static_cast<std::uint32_t>(q.v[k] >> 32);
      }
      s.used = 0;
    }
    return s.words[s.used++];
  }
  static double get_double(void* raw) { return static_cast<double>(get(raw)) / 4294967296.0; }  // [0, 1)
  static void set(void*, unsigned long) {}  // the counter is the seed
  static constexpr gsl_rng_type kType = {"granmix-philox-words", 0xffffffffUL, 0, sizeof(State), &set, &get, &get_double};

  State state_;
  gsl_rng rng_;
};

}  // namespace granmix::sim::detail
