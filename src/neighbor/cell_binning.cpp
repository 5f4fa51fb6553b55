#include "sable/neighbor/cell_binning.hpp"

#include <algorithm>
#include <numeric>

namespace sable {

std::vector<std::uint32_t> cell_order(const CellGrid& grid, const ParticleStore& p, std::size_t n) {
  const std::size_t n_cells = grid.cells();
  std::vector<std::uint32_t> cell(n);
  std::vector<std::uint32_t> start(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = static_cast<std::uint32_t>(grid.index(p.position[i]));
    ++start[cell[i] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> order(n);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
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
  b.cell_start.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++b.cell_start[static_cast<std::size_t>(grid.index(p.position[i])) + 1];
  std::partial_sum(b.cell_start.begin(), b.cell_start.end(), b.cell_start.begin());
  for (std::size_t c = 0; c < n_cells; ++c) {
    if (b.cell_start[c + 1] > b.cell_start[c]) {
      const int ci = static_cast<int>(c);
      b.cells_of_color[static_cast<std::size_t>(cell_color(grid.coords_of(ci)))].push_back(ci);
    }
  }
  return b;
}

}  // namespace sable
