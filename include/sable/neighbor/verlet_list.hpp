// Half Verlet lists in compressed rows: the partners j of particle i are those within the pair
// cutoff plus the skin at the last rebuild, found in i's own cell (j after i) and in the 13 cells of
// the half stencil. Each entry carries the contact history of the laws in use (`width` doubles).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sable/neighbor/cell_binning.hpp"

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

// Builds the list of particles [0, n) for pairs with gap < reach (reach = largest interaction gap
// plus skin). Requires particles in cell order with `bins` made from them. Particles from
// n_owned on are ghosts: a pair of two ghosts is left out (another rank computes it).
PairList build_pair_list(const CellGrid& grid, const CellBinning& bins, const ParticleStore& p,
                         std::size_t n, double reach, int width, std::size_t n_owned);
inline PairList build_pair_list(const CellGrid& grid, const CellBinning& bins, const ParticleStore& p,
                                std::size_t n, double reach, int width) {
  return build_pair_list(grid, bins, p, n, reach, width, n);
}

}  // namespace sable
