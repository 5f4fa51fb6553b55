// Generic, law-agnostic traversal of a half pair list over colored blocks of cells, threaded with
// OpenMP. Colors run one after another; the blocks of one color run in parallel and never write the
// same particle (neighbor/cell_grid.hpp). A particle's contributions are therefore always added in
// the order (color, position in its writer block's loop), whatever the number of threads: forces
// are bit-identical for any OMP_NUM_THREADS, with no atomics and no locks. Particles are stored
// block by block, so each block streams through one stretch of the arrays and of the list.
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "sable/core/parallel.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/near_list.hpp"
#include "sable/neighbor/verlet_list.hpp"

namespace sable {

// How threads share each color: a thread starts with the blocks whose first particle (in storage
// order) lies in its share of the storage, the same contiguous share for every color and the one
// the per-particle loops' static schedule gives it. A thread then works on the same region of space
// through all colors and phases, and its grains stay in its core's cache; splitting each color at
// equal work instead gave each color another split, and two threads ran 1.3× one on 32 400 grains
// (docs/performance.md). A thread that has run its share takes the blocks left at the near end of
// another's (work stealing, BlockRun): shares of equal storage are not of equal work, and each
// color waits for its slowest thread. Which thread runs a block never changes the bits (blocks of a
// color write disjoint grains). Made with the lists, once per rebuild.
struct TraversalPlan {
  // Per color: the blocks by their first particle (ghost-only blocks come last), and those firsts.
  std::array<std::vector<std::uint32_t>, kColors> by_first, sorted_first;
  std::uint32_t particles = 0;  // particles binned
};

inline TraversalPlan plan_traversal(const CellBinning& bins, std::uint32_t particles) {
  TraversalPlan plan;
  plan.particles = particles;
  for (int color = 0; color < kColors; ++color) {
    const auto& blocks = bins.blocks_of_color[static_cast<std::size_t>(color)];
    std::vector<std::uint32_t> first(blocks.size());  // per block: its first particle
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      std::uint32_t f = particles;
      for (std::uint32_t ci = blocks[b].first; ci < blocks[b].last; ++ci) f = std::min(f, bins.begin(bins.cells[ci]));
      first[b] = f;
    }
    auto& order = plan.by_first[static_cast<std::size_t>(color)];
    order.resize(blocks.size());
    for (std::uint32_t b = 0; b < order.size(); ++b) order[b] = b;
    std::stable_sort(order.begin(), order.end(), [&first](std::uint32_t a, std::uint32_t b) { return first[a] < first[b]; });
    auto& sorted = plan.sorted_first[static_cast<std::size_t>(color)];
    sorted.resize(order.size());
    for (std::size_t b = 0; b < order.size(); ++b) sorted[b] = first[order[b]];
  }
  return plan;
}

// One thread's run [begin, end) of a color's blocks (positions in plan.by_first), packed into one
// atomic word so that its owner, taking from one end, and a thief, taking from the other, never
// take the same block.
class alignas(64) BlockRun {
 public:
  void assign(std::uint32_t begin, std::uint32_t end) { word_.store(pack(begin, end), std::memory_order_relaxed); }
  // The lowest (low) or highest position left; false once none is.
  bool take(bool low, std::uint32_t& position) {
    std::uint64_t w = word_.load(std::memory_order_relaxed);
    for (;;) {
      const auto begin = static_cast<std::uint32_t>(w >> 32);
      const auto end = static_cast<std::uint32_t>(w);
      if (begin >= end) return false;
      const std::uint64_t next = low ? pack(begin + 1, end) : pack(begin, end - 1);
      if (word_.compare_exchange_weak(w, next, std::memory_order_relaxed)) {
        position = low ? begin : end - 1;
        return true;
      }
    }
  }

 private:
  static std::uint64_t pack(std::uint32_t begin, std::uint32_t end) { return (std::uint64_t{begin} << 32) | end; }
  std::atomic<std::uint64_t> word_{0};
};

// The entries k = (i, j) of one block's rows, in storage order: body(i, j, k).
template <class Body>
void for_each_pair_in_block(const CellBinning& bins, const PairList& list, const CellBinning::Block& block, Body&& body) {
  for (std::uint32_t ci = block.first; ci < block.last; ++ci) {
    const int c = bins.cells[ci];
    for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i)
      for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) body(i, list.partner[k], k);
  }
}

// The same for a near list (neighbor/near_list.hpp): its entries of the block's rows, each as
// body(i, j, k) with k the Verlet list's entry, in the same order.
template <class Body>
void for_each_pair_in_block(const CellBinning& bins, const NearRows& rows, const CellBinning::Block& block, Body&& body) {
  const PairList& list = rows.pairs;
  const NearList& near = rows.near;
  for (std::uint32_t ci = block.first; ci < block.last; ++ci) {
    const int c = bins.cells[ci];
    for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i)
      for (std::uint32_t e = near.row_start[i]; e < near.row_start[i + 1]; ++e) {
        const std::uint32_t k = near.entry[e];
        body(i, list.partner[k], k);
      }
  }
}

// Every block, color after color; the blocks of one color run in parallel (plan =
// plan_traversal(bins, particles)). make_worker() is called once by each thread; its worker gets
// worker.block(b) for each block the thread runs and worker.color_done() after the thread's last
// block of each color, before the threads meet: a kernel that gathers contacts into batches across
// blocks flushes them there (blocks of one color never share a grain they write). Before any block
// runs, each thread calls before(first, last) on its share of the particles [first, last) (all of
// them when one thread runs): per-particle work that must precede the pairs (zeroing the
// resultants) needs no parallel region of its own, and leaves the grains in the cache of the
// thread that works on them next.
template <class MakeWorker, class Before>
void for_each_block_colored(const CellBinning& bins, const TraversalPlan& plan, MakeWorker&& make_worker,
                            Before&& before) {
  const bool threaded = bins.cells.size() >= kParallelCells && omp_get_max_threads() > 1;
  if (!threaded) {
    before(std::uint32_t{0}, plan.particles);
    auto worker = make_worker();
    for (const auto& blocks : bins.blocks_of_color) {
      for (const auto& block : blocks) worker.block(block);
      worker.color_done();
    }
    return;
  }
  std::vector<std::array<BlockRun, kColors>> runs(static_cast<std::size_t>(omp_get_max_threads()));
#pragma omp parallel
  {
    auto worker = make_worker();
    const int threads = omp_get_num_threads();
    const int me = omp_get_thread_num();
    // This thread's share of the storage, [lo, hi) as a static schedule over the particles, gives
    // its run of each color's blocks.
    auto share_edge = [&](int t) { return static_cast<std::uint32_t>(std::uint64_t{plan.particles} * t / threads); };
    before(share_edge(me), share_edge(me + 1));
    for (int color = 0; color < kColors; ++color) {
      const auto& sorted = plan.sorted_first[static_cast<std::size_t>(color)];
      const auto at = [&](std::uint32_t edge) {
        return static_cast<std::uint32_t>(std::lower_bound(sorted.begin(), sorted.end(), edge) - sorted.begin());
      };
      const std::uint32_t end = me + 1 == threads ? static_cast<std::uint32_t>(sorted.size()) : at(share_edge(me + 1));
      runs[static_cast<std::size_t>(me)][static_cast<std::size_t>(color)].assign(at(share_edge(me)), end);
    }
#pragma omp barrier
    // Even threads run their share upwards, odd ones downwards: the blocks a thief takes (the other
    // end) are those next to its own region.
    auto upwards = [](int t) { return t % 2 == 0; };
    for (int color = 0; color < kColors; ++color) {
      const auto c = static_cast<std::size_t>(color);
      const auto& blocks = bins.blocks_of_color[c];
      if (blocks.empty()) continue;  // every thread sees it: no barrier to miss
      const auto& order = plan.by_first[c];
      std::uint32_t position = 0;
      while (runs[static_cast<std::size_t>(me)][c].take(upwards(me), position)) worker.block(blocks[order[position]]);
      // The partner first (its near end borders this thread's region), then the others.
      for (int v = 0; v < threads; ++v) {
        const int victim = v == 0 ? (me ^ 1) : (v == (me ^ 1) ? me : v);
        if (victim == me || victim >= threads) continue;
        while (runs[static_cast<std::size_t>(victim)][c].take(!upwards(victim), position))
          worker.block(blocks[order[position]]);
      }
      worker.color_done();
#pragma omp barrier
    }
  }
}

}  // namespace sable
