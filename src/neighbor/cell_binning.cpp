#include "sable/neighbor/cell_binning.hpp"

#include <algorithm>
#include <numeric>

#include "sable/core/error.hpp"

namespace sable {

std::vector<std::uint32_t> cell_order(const CellGrid& grid, const ParticleStore& p, std::size_t first,
                                      std::size_t last) {
  const std::size_t n_cells = grid.cells();
  const std::size_t n = last - first;
  std::vector<std::uint32_t> cell(n);
  std::vector<std::uint32_t> start(n_cells + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    cell[k] = static_cast<std::uint32_t>(grid.index(p.position[first + k]));
    ++start[cell[k] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> by_cell(n);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < n; ++k) by_cell[fill[cell[k]]++] = static_cast<std::uint32_t>(first + k);
  // Cells in traversal order, and by global id inside a cell: the order depends only on the state.
  std::vector<std::uint32_t> order;
  order.reserve(n);
  grid.for_each_cell_in_blocks([&](int c, bool) {
    const auto b = by_cell.begin() + start[static_cast<std::size_t>(c)];
    const auto e = by_cell.begin() + start[static_cast<std::size_t>(c) + 1];
    if (e - b > 1) std::sort(b, e, [&p](std::uint32_t x, std::uint32_t y) { return p.id[x] < p.id[y]; });
    order.insert(order.end(), b, e);
  });
  return order;
}

CellBinning bin_sorted(const CellGrid& grid, const ParticleStore& p, std::size_t n) {
  CellBinning b;
  const std::size_t n_cells = grid.cells();
  b.cell_begin.assign(n_cells, 0);
  b.cell_end.assign(n_cells, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<std::size_t>(grid.index(p.position[i]));
    const auto u = static_cast<std::uint32_t>(i);
    if (b.cell_end[c] == 0) {
      b.cell_begin[c] = u;
    } else if (b.cell_end[c] != u) {
      throw RunError("cell binning: the particles of a cell are not contiguous (internal error)");
    }
    b.cell_end[c] = u + 1;
  }
  // Non-empty cells block by block; a block's run of them goes to its color.
  int color = 0;
  std::uint32_t block_first = 0;
  auto flush = [&] {
    const auto last = static_cast<std::uint32_t>(b.cells.size());
    if (last > block_first) b.blocks_of_color[static_cast<std::size_t>(color)].push_back({block_first, last});
    block_first = last;
  };
  grid.for_each_cell_in_blocks([&](int c, bool first_of_block) {
    if (first_of_block) {
      flush();
      color = grid.block_color(c);
    }
    if (b.cell_end[static_cast<std::size_t>(c)] != 0) b.cells.push_back(c);  // end ≥ 1 once filled
  });
  flush();
  return b;
}

}  // namespace sable
