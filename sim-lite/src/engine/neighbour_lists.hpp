#pragma once
// Symmetric neighbour lists with a shell, and the cells of list centres they are
// rebuilt from (docs/sampler.md §2). A list holds every pair whose list centres are
// closer than sigma_ij + 2 d; a particle re-centres its list when it has moved d from
// its centre. Cells are used only to rebuild a list, never to predict.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "engine/records.hpp"
#include "engine/tuning.hpp"
#include "engine/vector_pair_scan.hpp"

namespace granmix::sim::engine {

class NeighbourLists {
 public:
  // Cells at least `cutoff_width` = sigma_max + 2 d wide over an Lx x Ly box. Returns
  // false (the box is too small for 3 x 3 cells) and leaves the lists unusable.
  bool configure(double Lx, double Ly, const double (&sigma)[2][2], double shell) {
    double sigma_max = 0.0;
    for (const auto& row : sigma)
      for (double s : row) sigma_max = std::max(sigma_max, s);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        const double r = sigma[a][b] + 2.0 * shell * (1.0 + 1e-6);  // a round-off margin
        cutoff2_[a][b] = r * r;
      }
    for (int code = 0; code < 9; ++code) {
      image_x[code] = (code % 3 - 1) * Lx;
      image_y[code] = (code / 3 - 1) * Ly;
    }
    cell_width_ = (sigma_max + 2.0 * shell) * 1.0001;
    ncx_ = static_cast<int>(std::floor(Lx / cell_width_));
    ncy_ = static_cast<int>(std::floor(Ly / cell_width_));
    if (ncx_ < 3 || ncy_ < 3) return false;
    wx_ = Lx / ncx_;
    wy_ = Ly / ncy_;
    const std::size_t cells = static_cast<std::size_t>(ncx_) * ncy_;
    count_.assign(cells, 0);
    members_.assign(cells * capacity_, CellEntry{});
    stencil_.assign(cells, {});
    stencil_image_.assign(cells, {});
    for (int cy = 0; cy < ncy_; ++cy)
      for (int cx = 0; cx < ncx_; ++cx) {
        const int c = cy * ncx_ + cx;
        int k = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx, ++k) {
            stencil_[c][k] = ((cy + dy + ncy_) % ncy_) * ncx_ + (cx + dx + ncx_) % ncx_;
            const int sx = cx + dx < 0 ? -1 : cx + dx >= ncx_ ? 1 : 0;
            const int sy = cy + dy < 0 ? -1 : cy + dy >= ncy_ ? 1 : 0;
            stencil_image_[c][k] = static_cast<std::uint8_t>((sx + 1) + 3 * (sy + 1));
          }
      }
    return true;
  }
  double cell_width() const { return cell_width_; }

  // ---- cells of list centres ----
  std::size_t cell_count() const { return count_.size(); }
  int cell_of(double x, double y) const {
    int cx = static_cast<int>(x / wx_), cy = static_cast<int>(y / wy_);
    cx = std::clamp(cx, 0, ncx_ - 1);
    cy = std::clamp(cy, 0, ncy_ - 1);
    return cy * ncx_ + cx;
  }
  const std::array<std::int32_t, 9>& stencil(int c) const { return stencil_[c]; }
  // i (list centre x, y; species) joins cell c; its slot in the cell is kept in `slot`.
  void cell_insert(std::int32_t i, int c, double x, double y, int species, std::int32_t& slot) {
    if (count_[c] == capacity_) grow_cells();
    slot = count_[c];
    members_[static_cast<std::size_t>(c) * capacity_ + count_[c]++] = {x, y, i, species};
  }
  // i (at `slot` of cell c) leaves it; the cell's last member takes the slot.
  template <class ColdRecords>
  void cell_remove(std::int32_t slot, int c, ColdRecords& C) {
    const CellEntry last = members_[static_cast<std::size_t>(c) * capacity_ + --count_[c]];
    members_[static_cast<std::size_t>(c) * capacity_ + slot] = last;
    C[last.index].slot = slot;
  }
  void cell_move_within(std::int32_t slot, int c, double x, double y) {
    CellEntry& entry = members_[static_cast<std::size_t>(c) * capacity_ + slot];
    entry.x = x;
    entry.y = y;
  }
  void clear_cells() { std::fill(count_.begin(), count_.end(), 0); }
  // The particles in cell order (the order a renumbering gives them).
  std::vector<std::int32_t> cell_order() const {
    std::vector<std::int32_t> order;
    for (std::size_t c = 0; c < count_.size(); ++c)
      for (int k = 0; k < count_[c]; ++k) order.push_back(members_[c * capacity_ + k].index);
    return order;
  }

  // ---- lists ----
  std::uint32_t* list_of(std::int32_t i) { return lists_.data() + static_cast<std::size_t>(i) * stride_; }
  const std::uint32_t* list_of(std::int32_t i) const { return lists_.data() + static_cast<std::size_t>(i) * stride_; }
  std::size_t stride() const { return stride_; }
  // kVectorScanSlack entries of room after the last list: the vector pair test reads past a list's end.
  void clear_lists(std::size_t n) { lists_.assign(n * stride_ + kVectorScanSlack, 0); }
  double mean_length(std::size_t n) const {
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) total += lists_[i * stride_];
    return total / static_cast<double>(n);
  }

  // Adds every particle whose list centre is within the list cutoff of i's (centre
  // cx, cy; species a) to both lists; with `only_higher`, only partners j > i (the
  // initial build).
  void collect(std::int32_t i, double cx, double cy, int a, bool only_higher, std::size_t n) {
    const int own = cell_of(cx, cy);
    const auto& cells = stencil_[own];
    const auto& images = stencil_image_[own];
    for (int k = 0; k < 9; ++k) {
      const int code = images[k];
      const double ox = image_x[code] - cx, oy = image_y[code] - cy;
      const CellEntry* cell = members_.data() + static_cast<std::size_t>(cells[k]) * capacity_;
      for (std::int32_t m = 0; m < count_[cells[k]]; ++m) {
        const std::int32_t j = cell[m].index;
        if (j == i || (only_higher && j < i)) continue;
        const double dx = cell[m].x + ox, dy = cell[m].y + oy;
        if (dx * dx + dy * dy >= cutoff2_[a][cell[m].species]) continue;
        append(i, list_entry(j, code, cell[m].species), n);
        append(j, list_entry(i, 8 - code, a), n);
      }
    }
  }

  // i re-centres its list from (old_x, old_y) at `slot` to (x, y): it leaves every
  // neighbour's list, moves cell if needed and collects its neighbours anew.
  template <class ColdRecords>
  void recentre(std::int32_t i, double old_x, double old_y, double x, double y, int species, std::int32_t& slot,
                ColdRecords& C, std::size_t n) {
    std::uint32_t* list = list_of(i);
    const int old_cell = cell_of(old_x, old_y);
    const int c = cell_of(x, y);
    // The rebuild reads the 3 x 3 cells around c and edits the neighbours' lists:
    // start all those loads now rather than miss on them one by one.
    for (int k = 0; k < 9; ++k) {
      const CellEntry* cell = members_.data() + static_cast<std::size_t>(stencil_[c][k]) * capacity_;
      __builtin_prefetch(cell);
      __builtin_prefetch(reinterpret_cast<const char*>(cell) + 64);
    }
    for (std::uint32_t k = 1; k <= list[0]; ++k) __builtin_prefetch(list_of(entry_particle(list[k])), 1);
    for (std::uint32_t k = 1; k <= list[0]; ++k) erase(entry_particle(list[k]), i);
    list[0] = 0;
    if (c != old_cell) {
      cell_remove(slot, old_cell, C);
      cell_insert(i, c, x, y, species, slot);
    } else {
      cell_move_within(slot, c, x, y);
    }
    collect(i, x, y, species, false, n);
  }

  // Particle k becomes particle order[k] (new_index is the inverse permutation):
  // cell members and list entries are relabelled, nothing else changes.
  void relabel(const std::vector<std::int32_t>& order, const std::vector<std::int32_t>& new_index) {
    for (std::size_t c = 0; c < count_.size(); ++c)
      for (int k = 0; k < count_[c]; ++k)
        members_[c * capacity_ + k].index = new_index[members_[c * capacity_ + k].index];
    AlignedVector<std::uint32_t> relabelled(lists_.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::uint32_t* old_list = list_of(order[k]);
      relabelled[k * stride_] = old_list[0];
      for (std::uint32_t m = 1; m <= old_list[0]; ++m)
        relabelled[k * stride_ + m] = relabelled_entry(old_list[m], new_index[entry_particle(old_list[m])]);
    }
    lists_.swap(relabelled);
  }

  std::size_t memory_bytes() const {
    return members_.capacity() * sizeof(CellEntry) + count_.capacity() * sizeof(std::int32_t) +
           lists_.capacity() * sizeof(std::uint32_t) +
           stencil_.capacity() * (sizeof(stencil_[0]) + sizeof(stencil_image_[0]));
  }

  // Shift of periodic image `code` (list_entry), read by every pair prediction; 16 long, so
  // that any 4-bit code read past a list's end (vector_pair_scan.hpp) stays inside.
  double image_x[16]{}, image_y[16]{};

 private:
  void grow_cells() {  // a cell is full: double every cell's capacity (rare, O(N))
    const int old_capacity = capacity_;
    capacity_ *= 2;
    std::vector<CellEntry> bigger(count_.size() * capacity_);
    for (std::size_t c = 0; c < count_.size(); ++c)
      for (int k = 0; k < count_[c]; ++k) bigger[c * capacity_ + k] = members_[c * old_capacity + k];
    members_.swap(bigger);
  }
  void grow_lists(std::size_t n) {  // a list is full: double every list's room (rare, O(N))
    const std::size_t old_stride = stride_;
    stride_ *= 2;
    AlignedVector<std::uint32_t> bigger(n * stride_ + kVectorScanSlack);
    for (std::size_t i = 0; i < n; ++i)
      std::copy_n(lists_.begin() + i * old_stride, 1 + lists_[i * old_stride], bigger.begin() + i * stride_);
    lists_.swap(bigger);
  }
  void append(std::int32_t i, std::uint32_t entry, std::size_t n) {
    if (list_of(i)[0] + 1 == stride_) grow_lists(n);
    std::uint32_t* list = list_of(i);
    list[++list[0]] = entry;
  }
  void erase(std::int32_t i, std::int32_t j) {  // removes j from i's list
    std::uint32_t* list = list_of(i);
    const std::uint32_t len = list[0];
    for (std::uint32_t k = 1; k <= len; ++k)
      if (entry_particle(list[k]) == j) {
        list[k] = list[len];
        list[0] = len - 1;
        return;
      }
  }

  double cutoff2_[2][2]{};  // (sigma_ij + 2 d)^2
  double cell_width_ = 0.0;
  int ncx_ = 0, ncy_ = 0;
  double wx_ = 0, wy_ = 0;
  // Members of cell c: members_[c * capacity_ .. + count_[c]).
  std::vector<CellEntry> members_;
  std::vector<std::int32_t> count_;
  int capacity_ = tuning::kInitialCellCapacity;
  std::vector<std::array<std::int32_t, 9>> stencil_;
  std::vector<std::array<std::uint8_t, 9>> stencil_image_;  // image code of each stencil cell
  // Particle i's list is the cache-line-aligned block lists_[i * stride_ ..): its length, then its entries.
  AlignedVector<std::uint32_t> lists_;
  std::size_t stride_ = tuning::kInitialListStride;
};

}  // namespace granmix::sim::engine
