#pragma once
// The compacting scan's first pass four candidates at a time (AVX2, chosen at run time where
// the processor has it; docs/sampler.md §2, "The vector pair test"). The same operations in the
// same order as the scalar pass (Engine::collect_hits with a constant bound; no fused
// multiply-add), so the same hits bit for bit: only the number of instructions differs.
#include <cstdint>

#include "engine/records.hpp"

namespace granmix::sim::engine {

// Whether this build and this processor can run collect_hits_vector (x86-64 with AVX2).
bool vector_scan_available();

// Entries past a list's end the vector pass reads (and ignores): the lists keep this many
// entries of room after the last list (NeighbourLists), and the hit arrays as many after a
// full list (Engine::size_scratch).
constexpr int kVectorScanSlack = 4;

// For each of the n list entries: the pair test of engine/pair_kernel.hpp against the
// neighbour's hot record (entry_record), relative to (xi, yi) and (pvx, pvy) now, positions
// advanced by d_now = now - t_origin; the image shift of entry code k is (image_x[k],
// image_y[k]) (tables of 16, codes 9..15 unused), the contact distance squared contact2[species].
// The entries that may collide before `bound` (may_collide_before) are written, in list order,
// to c, b, disc (FixedPair) and hit (the entry); returns their number. Reads up to
// kVectorScanSlack - 1 entries past n and writes up to that many values past the hits.
int collect_hits_vector(const std::uint32_t* entries, int n, const Hot* records, const double* image_x,
                        const double* image_y, double xi, double yi, double pvx, double pvy, double d_now,
                        const double* contact2, double bound, double* c, double* b, double* disc, std::uint32_t* hit);

}  // namespace granmix::sim::engine
