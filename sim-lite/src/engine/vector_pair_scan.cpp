// The AVX2 first pass of the compacting pair scan (engine/vector_pair_scan.hpp). Only this
// function is compiled for AVX2 (a target attribute, not a flag for the whole file), and only
// called where the processor reports AVX2, so the library still runs on any x86-64.
#include "engine/vector_pair_scan.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define GRANMIX_VECTOR_SCAN 1
#endif

namespace granmix::sim::engine {

#if defined(GRANMIX_VECTOR_SCAN)

namespace {
// Left-packing permutations for a 4-bit hit mask: the selected lanes first, in order, as
// 32-bit lane indices of an 8-lane permute, for 64-bit values (two lanes each) and for the
// 32-bit entries.
struct LeftPack {
  alignas(32) std::int32_t wide[16][8];
  alignas(32) std::int32_t narrow[16][8];
  std::int32_t count[16];
};
constexpr LeftPack make_left_pack() {
  LeftPack t{};
  for (int mask = 0; mask < 16; ++mask) {
    int out = 0;
    for (int lane = 0; lane < 4; ++lane)
      if (mask & (1 << lane)) {
        t.wide[mask][2 * out] = 2 * lane;
        t.wide[mask][2 * out + 1] = 2 * lane + 1;
        t.narrow[mask][out] = lane;
        ++out;
      }
    t.count[mask] = out;
  }
  return t;
}
constexpr LeftPack kLeftPack = make_left_pack();

#define GRANMIX_AVX2 __attribute__((target("avx2"), always_inline)) inline
GRANMIX_AVX2 __m256d load_record(const char* base, int byte_offset) {
  return _mm256_loadu_pd(reinterpret_cast<const double*>(base + static_cast<std::uint32_t>(byte_offset)));
}
GRANMIX_AVX2 __m256d left_pack(__m256d v, __m256i lanes) {
  return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), lanes));
}
#undef GRANMIX_AVX2
}  // namespace

bool vector_scan_available() { return __builtin_cpu_supports("avx2"); }

__attribute__((target("avx2"))) int collect_hits_vector(const std::uint32_t* entries, int n, const Hot* records,
                                                         const double* image_x, const double* image_y, double xi,
                                                         double yi, double pvx, double pvy, double d_now,
                                                         const double* contact2, double bound, double* c_out,
                                                         double* b_out, double* disc_out, std::uint32_t* hit_out) {
  const char* base = reinterpret_cast<const char*>(records);
  const __m256d xi4 = _mm256_set1_pd(xi), yi4 = _mm256_set1_pd(yi);
  const __m256d pvx4 = _mm256_set1_pd(pvx), pvy4 = _mm256_set1_pd(pvy), d4 = _mm256_set1_pd(d_now);
  const __m256d sigma2_0 = _mm256_set1_pd(contact2[0]), sigma2_1 = _mm256_set1_pd(contact2[1]);
  const __m256d minus_2_bound = _mm256_set1_pd(-2.0 * bound);  // as before_bound: b (-2 best)
  const __m256d zero = _mm256_setzero_pd();
  const __m256d all_lanes = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m128i record_mask = _mm_set1_epi32(static_cast<int>(~kEntryLowMask));
  const __m128i image_mask = _mm_set1_epi32(static_cast<int>(kImageMask));
  const __m128i lanes = _mm_setr_epi32(0, 1, 2, 3);
  int hits = 0;
  for (int k = 0; k < n; k += 4) {
    const __m128i e = _mm_loadu_si128(reinterpret_cast<const __m128i*>(entries + k));
    const __m128i inside = _mm_cmplt_epi32(lanes, _mm_set1_epi32(n - k));  // the lanes inside the list
    // Four 32-byte records (x, y, vx, vy), one load each, transposed to x, y, vx, vy of four. A lane
    // past the list's end reads the first lane's record again: a random one would cost a cache miss.
    const __m128i offset = _mm_blendv_epi8(_mm_shuffle_epi32(_mm_and_si128(e, record_mask), 0),
                                           _mm_and_si128(e, record_mask), inside);
    const __m256d r0 = load_record(base, _mm_cvtsi128_si32(offset));
    const __m256d r1 = load_record(base, _mm_extract_epi32(offset, 1));
    const __m256d r2 = load_record(base, _mm_extract_epi32(offset, 2));
    const __m256d r3 = load_record(base, _mm_extract_epi32(offset, 3));
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1);  // x0 x1 vx0 vx1
    const __m256d t1 = _mm256_unpackhi_pd(r0, r1);  // y0 y1 vy0 vy1
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3);
    const __m256d t3 = _mm256_unpackhi_pd(r2, r3);
    const __m256d qx = _mm256_permute2f128_pd(t0, t2, 0x20), qvx = _mm256_permute2f128_pd(t0, t2, 0x31);
    const __m256d qy = _mm256_permute2f128_pd(t1, t3, 0x20), qvy = _mm256_permute2f128_pd(t1, t3, 0x31);
    const __m128i code = _mm_and_si128(e, image_mask);
    // (The masked form with every lane on: GCC 12 warns of the plain one's undefined source.)
    const __m256d shift_x = _mm256_mask_i32gather_pd(zero, image_x, code, all_lanes, 8);
    const __m256d shift_y = _mm256_mask_i32gather_pd(zero, image_y, code, all_lanes, 8);
    // Engine::relative and engine::fixed_pair, operation by operation.
    const __m256d dx = _mm256_add_pd(_mm256_add_pd(qx, _mm256_mul_pd(qvx, d4)), _mm256_sub_pd(shift_x, xi4));
    const __m256d dy = _mm256_add_pd(_mm256_add_pd(qy, _mm256_mul_pd(qvy, d4)), _mm256_sub_pd(shift_y, yi4));
    const __m256d dvx = _mm256_sub_pd(qvx, pvx4), dvy = _mm256_sub_pd(qvy, pvy4);
    const __m256d large = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm_slli_epi32(e, 31 - kImageBits)));
    const __m256d sigma2 = _mm256_blendv_pd(sigma2_0, sigma2_1, large);
    const __m256d c = _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), sigma2);
    const __m256d b = _mm256_add_pd(_mm256_mul_pd(dx, dvx), _mm256_mul_pd(dy, dvy));
    const __m256d v2 = _mm256_add_pd(_mm256_mul_pd(dvx, dvx), _mm256_mul_pd(dvy, dvy));
    const __m256d disc = _mm256_sub_pd(_mm256_mul_pd(b, b), _mm256_mul_pd(v2, c));
    // may_collide_before, and only the lanes inside the list.
    __m256d hit = _mm256_and_pd(_mm256_cmp_pd(b, zero, _CMP_LT_OQ), _mm256_cmp_pd(disc, zero, _CMP_GT_OQ));
    hit = _mm256_and_pd(hit, _mm256_cmp_pd(c, _mm256_mul_pd(b, minus_2_bound), _CMP_LT_OQ));
    hit = _mm256_and_pd(hit, _mm256_castsi256_pd(_mm256_cvtepi32_epi64(inside)));
    const int mask = _mm256_movemask_pd(hit);
    // The hits packed to the front, stored at the end of the hits so far.
    const __m256i wide = _mm256_load_si256(reinterpret_cast<const __m256i*>(kLeftPack.wide[mask]));
    _mm256_storeu_pd(c_out + hits, left_pack(c, wide));
    _mm256_storeu_pd(b_out + hits, left_pack(b, wide));
    _mm256_storeu_pd(disc_out + hits, left_pack(disc, wide));
    const __m256i narrow = _mm256_load_si256(reinterpret_cast<const __m256i*>(kLeftPack.narrow[mask]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(hit_out + hits),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(e), narrow)));
    hits += kLeftPack.count[mask];
  }
  return hits;
}

#else

bool vector_scan_available() { return false; }
int collect_hits_vector(const std::uint32_t*, int, const Hot*, const double*, const double*, double, double, double,
                        double, double, const double*, double, double*, double*, double*, std::uint32_t*) {
  return 0;  // never called: vector_scan_available() is false
}

#endif

}  // namespace granmix::sim::engine
