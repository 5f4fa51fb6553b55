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
  std::vector<std::uint32_t> order(n);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < n; ++k) order[fill[cell[k]]++] = static_cast<std::uint32_t>(first + k);
  // Inside a cell, by global id: the order then depends only on the state.
  for (std::size_t c = 0; c < n_cells; ++c) {
    if (start[c + 1] - start[c] > 1)
      std::sort(order.begin() + start[c], order.begin() + start[c + 1],
                [&p](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
  }
  return order;
}

CellBinning bin_sorted(const CellGrid& grid, const ParticleStore& p, std::size_t n) {
  CellBinning b;
  const std::size_t n_cells = grid.cells();
  b.cell_begin.assign(n_cells, 0);
  b.cell_end.assign(n_cells, 0);
  std::vector<int> filled;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<std::size_t>(grid.index(p.position[i]));
    const auto u = static_cast<std::uint32_t>(i);
    if (b.cell_end[c] == 0) {
      b.cell_begin[c] = u;
      filled.push_back(static_cast<int>(c));
    } else if (b.cell_end[c] != u) {
      throw RunError("cell binning: the particles of a cell are not contiguous (internal error)");
    }
    b.cell_end[c] = u + 1;
  }
  std::sort(filled.begin(), filled.end());
  for (const int c : filled) b.cells_of_color[static_cast<std::size_t>(cell_color(grid.coords_of(c)))].push_back(c);
  return b;
}

}  // namespace sable
