// Generic, law-agnostic traversal of a half pair list over colored blocks of cells, threaded with
// OpenMP. Colors run one after another; the blocks of one color run in parallel and never write the
// same particle (neighbor/cell_grid.hpp). A particle's contributions are therefore always added in
// the order (color, position in its writer block's loop), whatever the number of threads: forces
// are bit-identical for any OMP_NUM_THREADS, with no atomics and no locks. Particles are stored
// block by block, so each block streams through one stretch of the arrays and of the list.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sable/core/parallel.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/verlet_list.hpp"

namespace sable {

// How threads split each color: the running sum of the work (list entries + particles) over the
// color's blocks, so that threads cut a color at equal work, not at equal block counts (blocks at a
// packing's free surface are light). It changes only with the lists: made once per rebuild.
struct TraversalPlan {
  std::array<std::vector<std::uint64_t>, kColors> work_prefix;
};

inline TraversalPlan plan_traversal(const CellBinning& bins, const PairList& list) {
  TraversalPlan plan;
  for (int color = 0; color < kColors; ++color) {
    const auto& blocks = bins.blocks_of_color[static_cast<std::size_t>(color)];
    auto& prefix = plan.work_prefix[static_cast<std::size_t>(color)];
    prefix.assign(blocks.size() + 1, 0);
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      std::uint64_t w = 0;
      for (std::uint32_t ci = blocks[b].first; ci < blocks[b].last; ++ci) {
        const int c = bins.cells[ci];
        w += (list.row_start[bins.end(c)] - list.row_start[bins.begin(c)]) + (bins.end(c) - bins.begin(c));
      }
      prefix[b + 1] = prefix[b] + w;
    }
  }
  return plan;
}

// body(i, j, k) is called for every entry k = (i, j) of the list; plan = plan_traversal(bins, list).
template <class Body>
void for_each_pair_colored(const CellBinning& bins, const PairList& list, const TraversalPlan& plan, Body&& body) {
  auto run_block = [&](const CellBinning::Block& block) {
    for (std::uint32_t ci = block.first; ci < block.last; ++ci) {
      const int c = bins.cells[ci];
      for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i)
        for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) body(i, list.partner[k], k);
    }
  };
  const bool threaded = bins.cells.size() >= kParallelCells && omp_get_max_threads() > 1;
  if (!threaded) {
    for (const auto& blocks : bins.blocks_of_color)
      for (const auto& block : blocks) run_block(block);
    return;
  }
#pragma omp parallel
  {
    const auto threads = static_cast<std::uint64_t>(omp_get_num_threads());
    const auto me = static_cast<std::uint64_t>(omp_get_thread_num());
    for (int color = 0; color < kColors; ++color) {
      const auto& blocks = bins.blocks_of_color[static_cast<std::size_t>(color)];
      const auto& pre = plan.work_prefix[static_cast<std::size_t>(color)];
      // Each thread takes one contiguous run of the color's blocks, of about equal work: threads
      // meet only at the run ends (interleaved chunks made them share cache lines of the force
      // arrays everywhere and ran slower on two threads than on one, docs/performance.md).
      const std::uint64_t total = pre.back();
      const auto lo = static_cast<std::size_t>(std::lower_bound(pre.begin(), pre.end() - 1, total * me / threads) - pre.begin());
      const auto hi = static_cast<std::size_t>(std::lower_bound(pre.begin(), pre.end() - 1, total * (me + 1) / threads) - pre.begin());
      for (std::size_t b = lo; b < (me + 1 == threads ? blocks.size() : hi); ++b) run_block(blocks[b]);
#pragma omp barrier
    }
  }
}

}  // namespace sable
