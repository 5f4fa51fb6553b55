// Generic, law-agnostic traversal of a half pair list over colored cells, threaded with OpenMP.
// Colors run one after another; the cells of one color run in parallel and never write the same
// particle. A particle's contributions are therefore always added in the order (color, position in
// its writer cell's loop), whatever the number of threads: forces are bit-identical for any
// OMP_NUM_THREADS, with no atomics and no locks.
#pragma once

#include "sable/core/parallel.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/verlet_list.hpp"

namespace sable {

// body(i, j, k) is called for every entry k = (i, j) of the list.
template <class Body>
void for_each_pair_colored(const CellBinning& bins, const PairList& list, Body&& body) {
  std::size_t busy = 0;
  for (const auto& c : bins.cells_of_color) busy += c.size();
#pragma omp parallel if (busy >= kParallelCells)
  {
    for (int color = 0; color < kColors; ++color) {
      const auto& cells = bins.cells_of_color[static_cast<std::size_t>(color)];
      const long n_cells = static_cast<long>(cells.size());
      // Static: each thread takes one contiguous run of the color's cells, so threads meet only at
      // the run ends; interleaved dynamic chunks made the threads share cache lines of the force
      // arrays everywhere and ran slower on two threads than on one (docs/performance.md).
#pragma omp for schedule(static)
      for (long ci = 0; ci < n_cells; ++ci) {
        const int c = cells[static_cast<std::size_t>(ci)];
        for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i) {
          for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) body(i, list.partner[k], k);
        }
      }
    }
  }
}

}  // namespace sable
