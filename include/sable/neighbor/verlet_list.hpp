// Half Verlet lists in compressed rows: the partners j of particle i are those within the pair
// cutoff plus the skin at the last rebuild. A small grain finds its small partners in its own cell
// (j after i) and in the 13 cells of the half stencil; a large grain finds all its small partners
// and the large ones of higher id in the cube of its span (neighbor/search_range.hpp). Each entry
// carries the contact history of the laws in use (`width` doubles).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/search_range.hpp"

namespace sable {

struct PairList {
  std::vector<std::uint32_t> row_start;  // entries of particle i: [row_start[i], row_start[i+1])
  std::vector<std::uint32_t> partner;    // index of j
  std::vector<double> history;           // width doubles per entry
  int width = 0;

  std::size_t entries() const { return partner.size(); }
  double* state(std::size_t k) { return history.data() + k * static_cast<std::size_t>(width); }
  const double* state(std::size_t k) const { return history.data() + k * static_cast<std::size_t>(width); }
};

// Builds the list of particles [0, n) for pairs with gap < range.reach (largest interaction gap
// plus skin). Requires particles in cell order with `bins` made from them, and a grid whose cells
// are at least range.cell wide. Particles from n_owned on are ghosts: a pair of two ghosts is left
// out (another rank computes it).
PairList build_pair_list(const CellGrid& grid, const CellBinning& bins, const ParticleStore& p,
                         std::size_t n, const SearchRange& range, int width, std::size_t n_owned);
inline PairList build_pair_list(const CellGrid& grid, const CellBinning& bins, const ParticleStore& p,
                                std::size_t n, const SearchRange& range, int width) {
  return build_pair_list(grid, bins, p, n, range, width, n);
}

}  // namespace sable
