// Generic, law-agnostic traversal of a half pair list over colored blocks of cells, threaded with
// OpenMP. Blocks of one color never write the same particle (neighbor/cell_grid.hpp); two blocks
// that do run in color order, whichever threads run them. A particle's contributions are therefore
// always added in the order (color, position in its writer block's loop), whatever the number of
// threads: forces are bit-identical for any OMP_NUM_THREADS, with no atomics on the particles and
// no locks. Particles are stored block by block, so each block streams through one stretch of the
// arrays and of the list.
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <span>
#include <vector>

#include "sable/core/parallel.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/near_list.hpp"
#include "sable/neighbor/verlet_list.hpp"

namespace sable {

// How threads share the blocks: thread t zeroes the particles [share_edge[t], share_edge[t+1]) and
// runs the blocks whose first particle lies there, the same region of space through all colors and
// phases, so that its grains stay in its core's cache. The edges give each thread its fraction of
// the work (a grain, its pair entries and its wall entries count one each): equal at first, then
// in proportion to the speed each thread showed on its last share (next_share_fractions), since
// neither the count nor the cores are exact measures (on a shared host one core can be 1.25× the
// other for minutes).
//
// The threads never meet between colors. A block whose particles no other thread writes (an
// interior block) runs when its thread gets to it; a block that shares a particle with another
// thread's blocks (a boundary block) waits until those threads have zeroed their share and run
// every color below its own. Two blocks that write one particle therefore run in color order,
// whoever runs them, and each particle's contributions are added in the order (color, position in
// its writer block's loop) for any number of threads: the bits of one thread. Each thread runs a
// color's interior blocks before its boundary blocks, so that by the time it reaches the boundary
// its neighbors have long finished the color below. Eight colors cost one meeting per evaluation
// instead of nine, and a thread slow in one color catches up in the next instead of holding every
// other thread at each color's end (docs/performance.md).
struct TraversalPlan {
  struct Step {
    std::uint32_t block;                 // in bins.blocks_of_color[color]
    std::uint32_t wait_first, wait_end;  // the threads it waits for: [first, end) but its runner
  };
  std::uint32_t particles = 0;  // particles binned
  int threads = 1;              // the thread count it was made for
  bool split = false;           // false: one thread runs every block in order
  std::vector<std::uint32_t> share_edge;  // threads + 1 entries
  std::vector<std::uint64_t> share_work;  // per thread: the work of its share
  // Per thread: its blocks, color after color, interior ones first; color c's are
  // steps[t][color_start[t][c], color_start[t][c + 1]).
  std::vector<std::vector<Step>> steps;
  std::vector<std::array<std::uint32_t, kColors + 1>> color_start;
};

// The plan for `threads` threads over the binned particles [0, particles), whose pair entries are
// in `pairs` and wall entries (owned grains' rows only) in `walls`; thread t gets the fraction
// fractions[t] of the work (equal shares when empty).
TraversalPlan plan_traversal(const CellBinning& bins, const PairList& pairs, const PairList& walls,
                             std::uint32_t particles, int threads, std::span<const double> fractions = {});

// The fractions of the work for the next plan, from the last one and the seconds each of its
// threads was busy: each thread's speed (work per second) sets its fraction, averaged with the
// last fraction so that one noisy interval moves the edges only halfway.
std::vector<double> next_share_fractions(const TraversalPlan& plan, std::span<const double> busy);

// How far each thread has got through an evaluation: 1 once it has run before() on its share,
// c + 2 once it has run every block of colors ≤ c. One cache line each: every thread polls them.
class alignas(64) TraversalProgress {
 public:
  void publish(int value) { value_.store(value, std::memory_order_release); }
  void wait_until(int at_least) const;

 private:
  std::atomic<int> value_{0};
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
// plan_traversal(..., omp_get_max_threads())). make_worker() is called once by each thread; its
// worker gets worker.block(b) for each block the thread runs and worker.color_done() after the
// thread's last block of each color, before it tells the others so: a kernel that gathers contacts
// into batches across blocks flushes them there (blocks of one color never share a grain they
// write). Before any block runs, each thread calls before(first, last) on its share of the
// particles [first, last) (all of them when one thread runs): per-particle work that must precede
// the pairs (zeroing the resultants) needs no parallel region of its own, and leaves the grains in
// the cache of the thread that works on them next. Returns the seconds each thread was busy, from
// its start to its last block (none when one thread ran them all): what the next plan balances.
template <class MakeWorker, class Before>
std::vector<double> for_each_block_colored(const CellBinning& bins, const TraversalPlan& plan, MakeWorker&& make_worker,
                                           Before&& before) {
  auto in_order = [&] {
    before(std::uint32_t{0}, plan.particles);
    auto worker = make_worker();
    for (const auto& blocks : bins.blocks_of_color) {
      for (const auto& block : blocks) worker.block(block);
      worker.color_done();
    }
  };
  if (!plan.split) {
    in_order();
    return {};
  }
  std::vector<TraversalProgress> progress(static_cast<std::size_t>(plan.threads));
  std::vector<double> busy(static_cast<std::size_t>(plan.threads), 0.0);
#pragma omp parallel num_threads(plan.threads)
  {
    const int me = omp_get_thread_num();
    if (omp_get_num_threads() != plan.threads) {
      // The runtime gave fewer threads than asked for (nested or limited): the plan's blocks of
      // the missing threads would never run. One thread runs them all, in order.
      if (me == 0) in_order();
    } else {
      const double start_time = omp_get_wtime();
      const auto t = static_cast<std::size_t>(me);
      auto& mine = progress[t];
      auto worker = make_worker();
      before(plan.share_edge[t], plan.share_edge[t + 1]);
      mine.publish(1);
      const auto& steps = plan.steps[t];
      const auto& start = plan.color_start[t];
      for (int color = 0; color < kColors; ++color) {
        const auto c = static_cast<std::size_t>(color);
        const auto& blocks = bins.blocks_of_color[c];
        for (std::uint32_t s = start[c]; s < start[c + 1]; ++s) {
          const TraversalPlan::Step& step = steps[s];
          for (std::uint32_t u = step.wait_first; u < step.wait_end; ++u)
            if (u != t) progress[u].wait_until(color + 1);
          worker.block(blocks[step.block]);
        }
        worker.color_done();
        mine.publish(color + 2);
      }
      busy[t] = omp_get_wtime() - start_time;
    }
  }
  return busy;
}

}  // namespace sable
