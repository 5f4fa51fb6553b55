// Particles sorted by the grid's traversal order of cells (block by block, neighbor/cell_grid.hpp)
// and by global id inside a cell, so that the storage order (and with it every summation order)
// depends only on the state, never on threads or ranks. Owned particles and ghosts are sorted
// separately (owned first); a cell holds only one kind at a rebuild, so each cell's particles are
// still one contiguous run.
#pragma once

#include <cstdint>
#include <vector>

#include "sable/neighbor/cell_grid.hpp"
#include "sable/particles/particle_store.hpp"

namespace sable {

struct CellBinning {
  struct Block {
    std::uint32_t first, last;  // its non-empty cells: cells[first, last)
  };
  std::vector<std::uint32_t> cell_begin, cell_end;  // particles of cell c: [cell_begin[c], cell_end[c])
  std::vector<int> cells;                           // non-empty cells in traversal order
  std::array<std::vector<Block>, kColors> blocks_of_color;  // non-empty blocks of each color, in order

  std::uint32_t begin(int c) const { return cell_begin[static_cast<std::size_t>(c)]; }
  std::uint32_t end(int c) const { return cell_end[static_cast<std::size_t>(c)]; }
};

// The permutation of [first, last) (absolute indices) that sorts those particles by (cell in
// traversal order, id).
std::vector<std::uint32_t> cell_order(const CellGrid& grid, const ParticleStore& p, std::size_t first,
                                      std::size_t last);
inline std::vector<std::uint32_t> cell_order(const CellGrid& grid, const ParticleStore& p, std::size_t n) {
  return cell_order(grid, p, 0, n);
}

// Bins particles [0, n), each cell's particles contiguous and in (cell, id) order.
CellBinning bin_sorted(const CellGrid& grid, const ParticleStore& p, std::size_t n);

}  // namespace sable
