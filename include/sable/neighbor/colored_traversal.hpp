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
#include <functional>
#include <span>
#include <vector>

#include "sable/core/parallel.hpp"
#include "sable/core/thread_team.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/near_list.hpp"
#include "sable/neighbor/verlet_list.hpp"

namespace sable {

// How long a thread waiting for another spins before it yields its core. When the threads may
// share cores, the awaited one may need this very core: yield soon (256 pauses, ~5 µs on this
// host). When each has a core of its own, a yield helps none of them, and on a core that also runs
// another program it hands that program the rest of the time slice (milliseconds) while the
// others wait: spin ~37 µs (2048 pauses), past any wait of a running thread. Measured on the weak
// 1 × 2 case with a busy loop at nice 5 on one core: 2.35 s with the short wait, 1.53 s with the
// long one (1.14 s alone); with 4 threads on 2 cores the reverse, 1.70 s against 2.43 s
// (docs/performance.md, session 25).
inline constexpr int kSharedCorePatience = 1 << 8;
inline constexpr int kOwnCorePatience = 1 << 11;

// How threads share the blocks: thread t zeroes the particles [share_edge[t], share_edge[t+1]) and
// runs the blocks whose first particle lies there, the same region of space through all colors and
// phases, so that its grains stay in its core's cache. Each edge is a block's first particle, so
// a thread's blocks carry its share's work: equal shares to within half a block's (a grain, its
// pair entries and its wall entries count one each).
//
// The threads never meet between colors. A block whose particles no other thread writes (an
// interior block) runs when its thread gets to it; a block that shares a particle with another
// thread's blocks (a boundary block) waits until those threads have zeroed their share and finished
// every color below its own. Two blocks that write one particle therefore run in color order,
// whoever runs them, and each particle's contributions are added in the order (color, position in
// its writer block's loop) for any number of threads: the bits of one thread. Each thread runs a
// color's interior blocks before its boundary blocks, so that by the time it reaches the boundary
// its neighbors have long finished the color below. Eight colors cost one meeting per evaluation
// instead of nine (docs/performance.md).
struct TraversalPlan {
  struct Step {
    std::uint32_t block;                 // in bins.blocks_of_color[color]
    std::uint32_t wait_first, wait_end;  // the threads it waits for: [first, end) but its owner
  };
  std::uint32_t particles = 0;  // particles binned
  int threads = 1;              // the thread count it was made for
  bool split = false;           // false: one thread runs every block in order
  bool every_block = true;      // false: only the blocks of `steps` (ghost_phase_plan)
  std::vector<std::uint32_t> share_edge;  // threads + 1 entries
  // Per particle: 1 if blocks of more than one thread write it (its forces are final only once
  // every thread has finished), 0 if only its own thread's blocks do.
  std::vector<std::uint8_t> shared;
  // Per thread: its blocks, color after color, interior ones first; color c's are
  // steps[t][color_start[t][c], color_start[t][c + 1]).
  std::vector<std::vector<Step>> steps;
  std::vector<std::array<std::uint32_t, kColors + 1>> color_start;
  // Pauses a waiting thread spins before it yields its core (waiting_patience).
  int patience = kSharedCorePatience;
};

// The patience for `threads` threads: kOwnCorePatience when they are bound to places of their own
// (bound, places ≥ threads) or, unbound, the process may run on at least `cpus` ≥ threads CPUs.
int waiting_patience(int threads, int cpus, int places, bool bound);
// The same for this process's OpenMP binding (omp_get_proc_bind, omp_get_num_places) and CPU
// affinity (sched_getaffinity of the calling thread, which should be the initial one).
int waiting_patience(int threads);

// The plan for `threads` threads over the binned particles [0, particles), whose pair entries are
// in `pairs` and wall entries (owned grains' rows only) in `walls`, each thread with an equal share
// of the work.
TraversalPlan plan_traversal(const CellBinning& bins, const PairList& pairs, const PairList& walls,
                             std::uint32_t particles, int threads);

// The blocks that wait for the ghosts when a rank computes while their update travels
// (Halo::start_ghost_update): every block that reads or writes a ghost (the particles
// [first_ghost, particles)), and every block that shares a grain with one of those and has a
// higher color. Each grain's early blocks then all have lower colors than its late ones, so
// running the early blocks color after color, then the late ones color after color, adds every
// grain's contributions in the order (color, position in its writer block's loop): the bits of the
// traversal in color order, whatever the ghosts' arrival.
struct GhostWaits {
  std::array<std::vector<std::uint8_t>, kColors> late;  // per color, per block: 1 if it waits
  std::uint32_t early_blocks = 0, late_blocks = 0;
};
GhostWaits plan_ghost_waits(const CellBinning& bins, const PairList& pairs, std::uint32_t particles,
                            std::uint32_t first_ghost);

// A split plan's steps of one kind only: the blocks that need no ghost (late = false) or those
// that wait for them (late = true). Each thread keeps its share and its blocks' order, and every
// step whom it waits for. Traversing the early plan, then the late one, adds each grain's
// contributions in the order of one traversal of the whole plan (GhostWaits): what several
// threads a rank do while the ghosts travel.
TraversalPlan ghost_phase_plan(const TraversalPlan& plan, const GhostWaits& waits, bool late);

// How far each thread of one traversal has got: 1 once it has zeroed its share, c + 2 once every
// block of its colors ≤ c is done. Cache lines apart: every thread polls them.
class TraversalBoard {
 public:
  explicit TraversalBoard(const TraversalPlan& plan);
  void publish(std::size_t t, int progress) { threads_[t].progress.value.store(progress, std::memory_order_release); }
  bool reached(std::size_t t, int progress) const {
    return threads_[t].progress.value.load(std::memory_order_acquire) >= progress;
  }
  // The calling thread waits for thread t: it spins for the plan's patience, then yields
  // (waiting_patience).
  void wait_until_reached(std::size_t t, int progress) const;

 private:
  struct alignas(64) Counter {
    std::atomic<int> value{0};
  };
  struct Thread {
    Counter progress;
  };
  std::vector<Thread> threads_;
  int patience_;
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

// for_each_block_colored on one thread while the ghosts' update travels: before(0, particles),
// then color after color the blocks that need no ghost, asking arrived() after each until it says
// yes (MPI moves messages only inside its calls); then finish(), which writes the ghosts in; then
// color after color the late blocks. The same bits as color after color (GhostWaits).
template <class MakeWorker, class Before, class Arrived, class Finish>
void for_each_block_around_ghosts(const CellBinning& bins, const GhostWaits& waits, std::uint32_t particles,
                                  MakeWorker&& make_worker, Before&& before, Arrived&& arrived, Finish&& finish) {
  before(std::uint32_t{0}, particles);
  auto worker = make_worker();
  bool in = false;
  for (int late = 0; late < 2; ++late) {
    if (late == 1) finish();
    for (int color = 0; color < kColors; ++color) {
      const auto c = static_cast<std::size_t>(color);
      const auto& blocks = bins.blocks_of_color[c];
      const auto& mask = waits.late[c];
      for (std::size_t b = 0; b < blocks.size(); ++b) {
        if (mask[b] != late) continue;
        worker.block(blocks[b]);
        if (late == 0 && !in) in = arrived();
      }
      worker.color_done();
    }
  }
}

// What a thread does with its share [first, last) once its forces are final (the next step's kick
// and drift): tail(first, last, flags, false) once the thread has finished its colors, for the
// grains of its share that only its blocks write; tail(first, last, flags, true) once every
// thread has, for the others (flags: TraversalPlan::shared).
using ThreadTail = std::function<void(std::uint32_t first, std::uint32_t last, std::span<const std::uint8_t> flags, bool shared)>;

// Every block, color after color; the blocks of one color run in parallel (plan =
// plan_traversal(..., omp_get_max_threads())). make_worker() is called once by each thread; its
// worker gets worker.block(b) for each block the thread runs and worker.color_done() after the
// thread's last block of each color: a kernel that gathers contacts into batches across blocks
// flushes them there (blocks of one color never share a grain they write). Before any block runs,
// each thread calls before(first, last) on its share of the particles [first, last) (all of them
// when one thread runs): per-particle work that must precede the pairs (zeroing the resultants)
// needs no parallel region of its own, and leaves the grains in the cache of the thread that works
// on them next. The threads are the team's when it is running (core/thread_team.hpp), else a
// region's; tail, if given, runs on each thread's share as ThreadTail says.
template <class MakeWorker, class Before>
void for_each_block_colored(const CellBinning& bins, const TraversalPlan& plan, MakeWorker&& make_worker,
                            Before&& before, ThreadTeam* team = nullptr, const ThreadTail* tail = nullptr) {
  auto in_order = [&] {
    before(std::uint32_t{0}, plan.particles);
    auto worker = make_worker();
    for (int color = 0; color < kColors; ++color) {
      const auto c = static_cast<std::size_t>(color);
      const auto& blocks = bins.blocks_of_color[c];
      if (plan.every_block) {
        for (const auto& block : blocks) worker.block(block);
      } else {
        // Blocks of one color share no grain they write: any order among them gives the same bits.
        for (std::size_t t = 0; t < plan.steps.size(); ++t)
          for (std::uint32_t s = plan.color_start[t][c]; s < plan.color_start[t][c + 1]; ++s)
            worker.block(blocks[plan.steps[t][s].block]);
      }
      worker.color_done();
    }
  };
  if (!plan.split) {
    in_order();
    return;
  }
  const auto nt = static_cast<std::size_t>(plan.threads);
  TraversalBoard board(plan);
  fork(team, plan.threads, [&](int me, int team_size) {
    if (team_size != plan.threads) {
      // The runtime gave fewer threads than asked for (nested or limited): the plan's blocks of
      // the missing threads would never run. One thread runs them all, in order.
      if (me == 0) {
        in_order();
        if (tail != nullptr)
          for (std::size_t u = 0; u < nt; ++u) {
            (*tail)(plan.share_edge[u], plan.share_edge[u + 1], plan.shared, false);
            (*tail)(plan.share_edge[u], plan.share_edge[u + 1], plan.shared, true);
          }
      }
      return;
    }
    const auto t = static_cast<std::size_t>(me);
    auto worker = make_worker();
    before(plan.share_edge[t], plan.share_edge[t + 1]);
    board.publish(t, 1);
    for (int color = 0; color < kColors; ++color) {
      const auto c = static_cast<std::size_t>(color);
      for (std::uint32_t s = plan.color_start[t][c]; s < plan.color_start[t][c + 1]; ++s) {
        // After the other threads it shares grains with are ready.
        const TraversalPlan::Step& step = plan.steps[t][s];
        for (std::uint32_t w = step.wait_first; w < step.wait_end; ++w)
          if (w != t) board.wait_until_reached(w, color + 1);
        worker.block(bins.blocks_of_color[c][step.block]);
      }
      worker.color_done();
      board.publish(t, color + 2);
    }
    if (tail == nullptr) return;
    (*tail)(plan.share_edge[t], plan.share_edge[t + 1], plan.shared, false);
    for (std::size_t u = 0; u < nt; ++u)
      if (u != t) board.wait_until_reached(u, kColors + 1);
    (*tail)(plan.share_edge[t], plan.share_edge[t + 1], plan.shared, true);
  });
}

}  // namespace sable
