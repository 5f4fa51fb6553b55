// Particles sorted by cell, and by global id inside a cell, so that the storage order (and with
// it every summation order) depends only on the state, never on threads or ranks.
#pragma once

#include <cstdint>
#include <vector>

#include "sable/neighbor/cell_grid.hpp"
#include "sable/particles/particle_store.hpp"

namespace sable {

struct CellBinning {
  std::vector<std::uint32_t> cell_start;            // particles of cell c: [cell_start[c], cell_start[c+1])
  std::array<std::vector<int>, kColors> cells_of_color;  // non-empty cells of each color, ascending

  std::uint32_t begin(int c) const { return cell_start[static_cast<std::size_t>(c)]; }
  std::uint32_t end(int c) const { return cell_start[static_cast<std::size_t>(c) + 1]; }
};

// The permutation that sorts the first n particles by (cell, id).
std::vector<std::uint32_t> cell_order(const CellGrid& grid, const ParticleStore& p, std::size_t n);

// Bins particles [0, n) that are already in cell order.
CellBinning bin_sorted(const CellGrid& grid, const ParticleStore& p, std::size_t n);

}  // namespace sable
