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
// a thread's blocks carry its share's work. The edges give each thread its fraction of the work
// to within half a block's (a grain, its pair entries and its wall entries count one each):
// equal at first, then in proportion to the median speed each thread showed on its share
// (next_share_fractions), since neither the count nor the cores are exact measures (on a shared
// host one core can be 1.45× the other for minutes).
//
// The threads never meet between colors. A block whose particles no other thread writes (an
// interior block) runs when its thread gets to it; a block that shares a particle with another
// thread's blocks (a boundary block) waits until those threads have zeroed their share and finished
// every color below its own. Two blocks that write one particle therefore run in color order,
// whoever runs them, and each particle's contributions are added in the order (color, position in
// its writer block's loop) for any number of threads: the bits of one thread. Each thread runs a
// color's interior blocks before its boundary blocks, so that by the time it reaches the boundary
// its neighbors have long finished the color below. A thread that has run all its blocks takes
// blocks left in another's current color, from the far end of its run (work stealing): a thread
// slowed for a step by its core or by the host does not hold the others at the end. The owner of a
// color finishes it only once every taken block of it is done. Eight colors cost one meeting per
// evaluation instead of nine (docs/performance.md).
struct TraversalPlan {
  struct Step {
    std::uint32_t block;                 // in bins.blocks_of_color[color]
    std::uint32_t wait_first, wait_end;  // the threads it waits for: [first, end) but its owner
    std::uint32_t work;                  // its grains' work
  };
  std::uint32_t particles = 0;  // particles binned
  int threads = 1;              // the thread count it was made for
  bool split = false;           // false: one thread runs every block in order
  bool every_block = true;      // false: only the blocks of `steps` (ghost_phase_plan)
  std::vector<std::uint32_t> share_edge;  // threads + 1 entries
  std::vector<std::uint64_t> share_work;  // per thread: the work of its share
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
// in `pairs` and wall entries (owned grains' rows only) in `walls`; thread t gets the fraction
// fractions[t] of the work (equal shares when empty).
TraversalPlan plan_traversal(const CellBinning& bins, const PairList& pairs, const PairList& walls,
                             std::uint32_t particles, int threads, std::span<const double> fractions = {});

// What one thread did in a traversal: the seconds it spent on blocks and on its tail (ThreadTail),
// not counting its waits for the others (a speed, not a share of the region), and the blocks'
// work.
struct ThreadLoad {
  double seconds = 0.0;
  std::uint64_t work = 0;
};

// Each thread's median speed over several traversals (speeds[t]: thread t's work per second in
// each) as a fraction of the threads' summed medians: the shares that would have them finish
// together in a typical traversal. A core the host shares in time slices runs most traversals at
// full speed and a few not at all, and giving it less work would only idle it in the others; a
// core slower at every traversal moves the median. Empty when some thread has no traversal.
std::vector<double> median_speed_fractions(std::span<const std::vector<double>> speeds);
// The medians themselves (work per second); empty when some thread has no traversal.
std::vector<double> median_speeds(std::span<const std::vector<double>> speeds);
// Speeds as fractions of their sum; empty when they are none or sum to nothing.
std::vector<double> fractions_of(std::span<const double> speeds);

// The seconds a traversal of `work` saves on threads of the given speeds (work per second) when
// their shares of it go from the fractions `from` to `to`: the last thread to finish, at
// work × fraction / speed, sets a traversal's time.
double traversal_saving(std::span<const double> speeds, std::span<const double> from, std::span<const double> to,
                        double work);

// The fractions of the work for the next plan, from those the last one aimed at and the shares
// the threads' speeds call for (median_speed_fractions): halfway from one to the other, so that
// one noisy interval moves the edges only halfway; the aim itself when the speeds are empty (some
// thread measured nothing).
std::vector<double> next_share_fractions(std::span<const double> aim, std::span<const double> speed);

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

// One thread's run [begin, end) of a color's steps, packed into one atomic word so that its owner,
// taking from one end, and a thief, taking from the other, never take the same block.
class alignas(64) BlockRun {
 public:
  void assign(std::uint32_t begin, std::uint32_t end) { word_.store(pack(begin, end), std::memory_order_relaxed); }
  // The lowest (low) or highest position left; false once none is.
  bool take(bool low, std::uint32_t& position);
  bool empty() const {
    const std::uint64_t w = word_.load(std::memory_order_relaxed);
    return static_cast<std::uint32_t>(w >> 32) >= static_cast<std::uint32_t>(w);
  }

 private:
  static std::uint64_t pack(std::uint32_t begin, std::uint32_t end) { return (std::uint64_t{begin} << 32) | end; }
  std::atomic<std::uint64_t> word_{0};
};

// What the threads of one traversal tell each other. Per thread: how far it has got (1 once it has
// zeroed its share, c + 2 once every block of its colors ≤ c is done, taken ones included), its
// runs, and per color the blocks not yet done. Cache lines apart: every thread polls them.
class TraversalBoard {
 public:
  explicit TraversalBoard(const TraversalPlan& plan);
  BlockRun& run(std::size_t t, int color) { return threads_[t].runs[static_cast<std::size_t>(color)]; }
  void publish(std::size_t t, int progress) { threads_[t].progress.value.store(progress, std::memory_order_release); }
  bool reached(std::size_t t, int progress) const {
    return threads_[t].progress.value.load(std::memory_order_acquire) >= progress;
  }
  // Thread `me` waits: it spins for the plan's patience, then yields (waiting_patience). The
  // seconds it waits add up in waited(me); the clock is read only when there is a wait.
  void wait_until_reached(std::size_t me, std::size_t t, int progress) {
    if (!reached(t, progress)) threads_[me].waited += wait_for_progress(t, progress);
  }
  void pause(int& spins) const;
  int patience() const { return patience_; }
  // Blocks of thread t's color done, after their contributions were added (release).
  void done(std::size_t t, int color, std::uint32_t blocks) {
    threads_[t].left[static_cast<std::size_t>(color)].value.fetch_sub(blocks, std::memory_order_acq_rel);
  }
  void wait_until_done(std::size_t me, std::size_t t, int color) {
    if (threads_[t].left[static_cast<std::size_t>(color)].value.load(std::memory_order_acquire) != 0)
      threads_[me].waited += wait_for_blocks(t, color);
  }
  double waited(std::size_t me) const { return threads_[me].waited; }

 private:
  double wait_for_progress(std::size_t t, int progress) const;
  double wait_for_blocks(std::size_t t, int color) const;
  struct alignas(64) Counter {
    std::atomic<int> value{0};
  };
  struct alignas(64) Left {
    std::atomic<std::uint32_t> value{0};
  };
  struct Thread {
    Counter progress;
    std::array<BlockRun, kColors> runs;
    std::array<Left, kColors> left;
    alignas(64) double waited = 0.0;  // written by its own thread only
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
// and drift): tail(first, last, flags, false) once the thread has finished its colors and taken
// what it could of the others' blocks, for the grains of its share that only its blocks write
// (all its blocks, taken ones included, are then done); tail(first, last, flags, true) once every
// thread has, for the others (flags: TraversalPlan::shared).
using ThreadTail = std::function<void(std::uint32_t first, std::uint32_t last, std::span<const std::uint8_t> flags, bool shared)>;

// Every block, color after color; the blocks of one color run in parallel (plan =
// plan_traversal(..., omp_get_max_threads())). make_worker() is called once by each thread; its
// worker gets worker.block(b) for each block the thread runs and worker.color_done() after the
// thread's last block of each color and after each block it takes from another thread, before it
// counts them done: a kernel that gathers contacts into batches across blocks flushes them there
// (blocks of one color never share a grain they write). Before any block runs, each thread calls
// before(first, last) on its share of the particles [first, last) (all of them when one thread
// runs): per-particle work that must precede the pairs (zeroing the resultants) needs no parallel
// region of its own, and leaves the grains in the cache of the thread that works on them next.
// Returns what each thread did (none when one thread ran them all): what the next plan balances.
// The threads are the team's when it is running (core/thread_team.hpp), else a region's; tail,
// if given, runs on each thread's share as ThreadTail says.
template <class MakeWorker, class Before>
std::vector<ThreadLoad> for_each_block_colored(const CellBinning& bins, const TraversalPlan& plan,
                                               MakeWorker&& make_worker, Before&& before,
                                               ThreadTeam* team = nullptr, const ThreadTail* tail = nullptr) {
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
    return {};
  }
  const auto nt = static_cast<std::size_t>(plan.threads);
  TraversalBoard board(plan);
  std::vector<ThreadLoad> load(nt);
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
    } else {
      const double start_time = omp_get_wtime();
      const auto t = static_cast<std::size_t>(me);
      // The tally stays in the thread's own frame until the end: load's entries share a cache
      // line, which a store at every block would bounce between the cores.
      ThreadLoad mine;
      auto worker = make_worker();
      // Step s of thread u's color: after the other threads it shares grains with are ready.
      auto run_step = [&](std::size_t u, int color, std::uint32_t s) {
        const TraversalPlan::Step& step = plan.steps[u][s];
        for (std::uint32_t w = step.wait_first; w < step.wait_end; ++w)
          if (w != u) board.wait_until_reached(t, w, color + 1);
        worker.block(bins.blocks_of_color[static_cast<std::size_t>(color)][step.block]);
        mine.work += step.work;
      };
      before(plan.share_edge[t], plan.share_edge[t + 1]);
      board.publish(t, 1);
      for (int color = 0; color < kColors; ++color) {
        std::uint32_t s = 0, ran = 0;
        while (board.run(t, color).take(true, s)) run_step(t, color, s), ++ran;
        worker.color_done();
        board.done(t, color, ran);
        board.wait_until_done(t, t, color);  // blocks taken by others
        board.publish(t, color + 2);
      }
      // Then the blocks left in the others' colors, the partner first (its far end borders this
      // thread's region), until none is left anywhere, or none could be taken for the plan's
      // patience: the thread then goes on. Returns the seconds its blocks took. Yielding here
      // instead gave a program sharing the core the rest of its time slice each step, and the
      // region's end waited for it: 4 ms a step (docs/performance.md, session 25).
      auto steal = [&] {
        double ran = 0.0;
        int spins = 0;
        for (bool left = true; left;) {
          left = false;
          bool took = false;
          for (std::size_t v = 0; v < nt; ++v) {
            const std::size_t victim = v == 0 ? (t ^ 1) : (v == (t ^ 1) ? t : v);
            if (victim == t || victim >= nt) continue;
            int color = 0;
            while (color < kColors && board.run(victim, color).empty()) ++color;
            if (color == kColors) continue;
            left = true;
            // The victim's own colors below must be done: its blocks of one color are interior
            // to each other only.
            std::uint32_t s = 0;
            if (!board.reached(victim, color + 1) || !board.run(victim, color).take(false, s)) continue;
            const double taken_at = omp_get_wtime();
            run_step(victim, color, s);
            worker.color_done();
            board.done(victim, color, 1);
            ran += omp_get_wtime() - taken_at;
            took = true;
            spins = 0;
            break;
          }
          if (left && !took) {
            if (spins >= board.patience()) break;
            board.pause(spins);
          }
        }
        return ran;
      };
      // The others' blocks before this thread's own tail: the tail (~10 % of the step) is work no
      // other thread can take without pulling the grains into its cache (session 29), so it goes
      // last, and a thread that finished its colors first evens out the colors' ends instead
      // (they ended a median 22 µs apart on a slow host, and a tail run first outlasted every
      // block left to take: docs/performance.md, session 30).
      const double colors_end = omp_get_wtime();
      const double stolen = steal();
      const double tail_at = omp_get_wtime();
      if (tail != nullptr) (*tail)(plan.share_edge[t], plan.share_edge[t + 1], plan.shared, false);
      // The tail's seconds count with the blocks' (each grain is a unit of their work): a core
      // the host slows may lose more at the tail than at the pairs, and the shares balance both.
      mine.seconds = (colors_end - start_time) + stolen + (omp_get_wtime() - tail_at);
      // Blocks that became free to take during the tail (a victim's next color).
      mine.seconds += steal();
      mine.seconds -= board.waited(t);  // its own blocks' waits and its taken blocks'
      if (tail != nullptr) {
        for (std::size_t u = 0; u < nt; ++u)
          if (u != t) board.wait_until_reached(t, u, kColors + 1);
        const double shared_at = omp_get_wtime();  // after the waits, which no span above holds
        (*tail)(plan.share_edge[t], plan.share_edge[t + 1], plan.shared, true);
        mine.seconds += omp_get_wtime() - shared_at;
      }
      load[t] = mine;
    }
  });
  return load;
}

}  // namespace sable
