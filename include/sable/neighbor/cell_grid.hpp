// A global, non-periodic grid of cubic cells over the simulation domain. Every rank uses the same
// origin, cell size and counts, so a cell index means the same region everywhere.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "sable/core/vec3.hpp"

namespace sable {

class CellGrid {
 public:
  CellGrid() = default;
  // Cells of edge ≥ min_cell covering [lo, hi], at most max_cells of them (cells are made larger
  // than min_cell when the domain is much larger than the grains need: empty cells cost memory
  // and rebuild time, larger cells only add candidates).
  CellGrid(const Vec3& lo, const Vec3& hi, double min_cell, std::size_t max_cells = std::size_t{1} << 24);

  std::array<int, 3> dims() const { return {nx_, ny_, nz_}; }
  std::size_t cells() const { return static_cast<std::size_t>(nx_) * ny_ * nz_; }
  Vec3 cell_size() const { return size_; }
  Vec3 origin() const { return lo_; }

  // Coordinates of the cell holding x; points outside the grid go to the nearest boundary cell
  // (clamping keeps neighbours in adjacent cells because it only shortens distances).
  std::array<int, 3> coords(const Vec3& x) const;
  int index(int ix, int iy, int iz) const { return ix + nx_ * (iy + ny_ * iz); }
  int index(const Vec3& x) const {
    const auto c = coords(x);
    return index(c[0], c[1], c[2]);
  }
  std::array<int, 3> coords_of(int cell) const { return {cell % nx_, (cell / nx_) % ny_, cell / (nx_ * ny_)}; }
  bool contains(int ix, int iy, int iz) const {
    return ix >= 0 && iy >= 0 && iz >= 0 && ix < nx_ && iy < ny_ && iz < nz_;
  }

  // Traversal blocks: boxes of block_edges() cells (per axis), in lexicographic block order, each
  // visited cell by cell in lexicographic order inside it. Particles are stored in this order, so
  // that a block's grains are contiguous and a block sweep streams through memory. The slowest axis
  // is the longer horizontal one and z the fastest: a packing settled under gravity then splits
  // into halves side by side, each with its share of every color's blocks, not into a full bottom
  // and a sparse top (the threads' shares of the traversal follow the storage order,
  // colored_traversal.hpp).
  void set_block_edges(const std::array<int, 3>& e) {
    for (int a = 0; a < 3; ++a) block_[a] = e[a] < 1 ? 1 : e[a];
  }
  void set_block_edge(int edge) { set_block_edges({edge, edge, edge}); }
  std::array<int, 3> block_edges() const { return block_; }
  // The 2 × 2 × 2 parity color of a cell's block.
  int block_color(int cell) const {
    const auto c = coords_of(cell);
    return (c[0] / block_[0]) % 2 + 2 * ((c[1] / block_[1]) % 2) + 4 * ((c[2] / block_[2]) % 2);
  }
  // f(cell, first_of_block) for every cell in traversal order.
  template <class F>
  void for_each_cell_in_blocks(F&& f) const {
    const std::array<int, 3> n{nx_, ny_, nz_};
    const int a = nx_ >= ny_ ? 0 : 1, b = 1 - a, c = 2;  // slowest, middle, fastest axis
    std::array<int, 3> lo{}, x{};
    const auto& e = block_;
    for (lo[a] = 0; lo[a] < n[a]; lo[a] += e[a])
      for (lo[b] = 0; lo[b] < n[b]; lo[b] += e[b])
        for (lo[c] = 0; lo[c] < n[c]; lo[c] += e[c]) {
          bool first = true;
          for (x[a] = lo[a]; x[a] < std::min(lo[a] + e[a], n[a]); ++x[a])
            for (x[b] = lo[b]; x[b] < std::min(lo[b] + e[b], n[b]); ++x[b])
              for (x[c] = lo[c]; x[c] < std::min(lo[c] + e[c], n[c]); ++x[c]) {
                f(index(x[0], x[1], x[2]), first);
                first = false;
              }
        }
  }

 private:
  Vec3 lo_;
  Vec3 size_;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::array<int, 3> block_{2, 2, 2};
};

// The half stencil: a cell pairs with itself and with these 13 neighbours (dz > 0, or dz = 0 and
// dy > 0, or dz = dy = 0 and dx > 0), so that each pair of cells is visited once.
inline constexpr std::array<std::array<int, 3>, 13> kHalfStencil = {{
    {1, 0, 0},
    {-1, 1, 0}, {0, 1, 0}, {1, 1, 0},
    {-1, -1, 1}, {0, -1, 1}, {1, -1, 1},
    {-1, 0, 1}, {0, 0, 1}, {1, 0, 1},
    {-1, 1, 1}, {0, 1, 1}, {1, 1, 1},
}};

// Colors of traversal blocks such that two blocks of one color never write the same particle. A
// grain writes the grains of the cells up to `s` cells away (s = 1 through the half stencil, more
// for a large grain of a polydisperse sample, neighbor/search_range.hpp); a block of edge B then
// writes its cells widened by s on every side. Two blocks of one parity color are B cells apart
// along some axis (B: the blocks' edge along it), so their footprints are disjoint when every
// edge is ≥ 2 s. (Single cells would need 3 × 3 × 2 = 18 colors,
// parallel-notes.md: 8 parity colors of cells are not enough; blocks of edge ≥ 2 make 8 enough.)
inline constexpr int kColors = 8;

}  // namespace sable
