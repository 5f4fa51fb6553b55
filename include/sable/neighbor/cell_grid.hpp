// A global, non-periodic grid of cubic cells over the simulation domain. Every rank uses the same
// origin, cell size and counts, so a cell index means the same region everywhere.
#pragma once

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

 private:
  Vec3 lo_;
  Vec3 size_;
  int nx_ = 1, ny_ = 1, nz_ = 1;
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

// Colors such that two cells of one color never write the same cell through the half stencil.
// A cell's write footprint spans dx, dy ∈ {−1, 0, 1}, dz ∈ {0, 1}; footprints of two cells are
// disjoint when they differ by ≥ 3 in x or y or ≥ 2 in z, hence 3 × 3 × 2 = 18 colors
// (parallel-notes.md: 8 parity colors are not enough).
inline constexpr int kColors = 18;
inline int cell_color(const std::array<int, 3>& c) { return c[0] % 3 + 3 * (c[1] % 3) + 9 * (c[2] % 2); }

}  // namespace sable
