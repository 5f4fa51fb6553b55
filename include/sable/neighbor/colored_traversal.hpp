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

// How threads share each color: a thread takes the blocks whose first particle (in storage order)
// lies in its share of the storage, the same contiguous share for every color and the one the
// per-particle loops' static schedule gives it. A thread then works on the same region of space
// through all colors and phases, and its grains stay in its core's cache; splitting each color at
// equal work instead gave each color another split, and two threads ran 1.3× one on 32 400 grains
// (docs/performance.md). The grid's storage order makes the shares alike (cell_grid.hpp). Which
// thread runs a block never changes the bits. Made with the lists, once per rebuild.
struct TraversalPlan {
  std::array<std::vector<std::uint32_t>, kColors> block_first;  // per color and block: its first particle
  std::uint32_t particles = 0;                                  // particles binned
};

inline TraversalPlan plan_traversal(const CellBinning& bins, std::uint32_t particles) {
  TraversalPlan plan;
  plan.particles = particles;
  for (int color = 0; color < kColors; ++color) {
    const auto& blocks = bins.blocks_of_color[static_cast<std::size_t>(color)];
    auto& first = plan.block_first[static_cast<std::size_t>(color)];
    first.resize(blocks.size());
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      std::uint32_t f = particles;
      for (std::uint32_t ci = blocks[b].first; ci < blocks[b].last; ++ci) f = std::min(f, bins.begin(bins.cells[ci]));
      first[b] = f;
    }
  }
  return plan;
}

// The entries k = (i, j) of one block's rows, in storage order: body(i, j, k).
template <class Body>
void for_each_pair_in_block(const CellBinning& bins, const PairList& list, const CellBinning::Block& block, Body&& body) {
  for (std::uint32_t ci = block.first; ci < block.last; ++ci) {
    const int c = bins.cells[ci];
    for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i)
      for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) body(i, list.partner[k], k);
  }
}

// Every block, color after color; the blocks of one color run in parallel (plan =
// plan_traversal(bins, particles)). make_worker() is called once by each thread; its worker gets
// worker.block(b) for each block the thread runs and worker.color_done() after the thread's last
// block of each color, before the threads meet: a kernel that gathers contacts into batches across
// blocks flushes them there (blocks of one color never share a grain they write).
template <class MakeWorker>
void for_each_block_colored(const CellBinning& bins, const TraversalPlan& plan, MakeWorker&& make_worker) {
  const bool threaded = bins.cells.size() >= kParallelCells && omp_get_max_threads() > 1;
  if (!threaded) {
    auto worker = make_worker();
    for (const auto& blocks : bins.blocks_of_color) {
      for (const auto& block : blocks) worker.block(block);
      worker.color_done();
    }
    return;
  }
#pragma omp parallel
  {
    auto worker = make_worker();
    const auto threads = static_cast<std::uint64_t>(omp_get_num_threads());
    const auto me = static_cast<std::uint64_t>(omp_get_thread_num());
    // This thread's share of the storage: [lo, hi), as a static schedule over the particles.
    const auto lo = static_cast<std::uint32_t>(plan.particles * me / threads);
    const auto hi = static_cast<std::uint32_t>(plan.particles * (me + 1) / threads);
    for (int color = 0; color < kColors; ++color) {
      const auto& blocks = bins.blocks_of_color[static_cast<std::size_t>(color)];
      const auto& first = plan.block_first[static_cast<std::size_t>(color)];
      for (std::size_t b = 0; b < blocks.size(); ++b)
        if (first[b] >= lo && (first[b] < hi || me + 1 == threads)) worker.block(blocks[b]);
      worker.color_done();
#pragma omp barrier
    }
  }
}

// body(i, j, k) is called for every entry k = (i, j) of the list.
template <class Body>
void for_each_pair_colored(const CellBinning& bins, const PairList& list, const TraversalPlan& plan, Body&& body) {
  struct PairWorker {
    const CellBinning& bins;
    const PairList& list;
    Body& body;
    void block(const CellBinning::Block& b) { for_each_pair_in_block(bins, list, b, body); }
    void color_done() {}
  };
  for_each_block_colored(bins, plan, [&] { return PairWorker{bins, list, body}; });
}

}  // namespace sable
