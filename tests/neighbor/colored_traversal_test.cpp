#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "sable/neighbor/colored_traversal.hpp"
#include "support/cloud.hpp"

namespace sable {
namespace {

using test::Cloud;
using test::make_cloud;

// A cloud of 4000 grains (size ratio `ratio`), its pair list and an empty wall list.
struct Scene {
  explicit Scene(double ratio = 1.0) : c(make_cloud(4000, 5e-4, ratio, 0.03, 3e-4, 11)) {}
  Cloud c;
  PairList pairs = build_pair_list(c.grid, c.bins, c.p, c.p.size(), c.range, 0);
  PairList walls{std::vector<std::uint32_t>(c.p.size() + 1, 0), {}, {}, 0};
  auto particles() const { return static_cast<std::uint32_t>(c.p.size()); }
};

// f(i) for each particle a block writes: its rows and their partners.
template <class F>
void for_each_written(const Scene& s, const CellBinning::Block& b, F&& f) {
  for_each_pair_in_block(s.c.bins, s.pairs, b, [&](std::uint32_t i, std::uint32_t j, std::uint32_t) { f(i), f(j); });
  for (std::uint32_t ci = b.first; ci < b.last; ++ci) {
    const int cell = s.c.bins.cells[ci];
    for (std::uint32_t i = s.c.bins.begin(cell); i < s.c.bins.end(cell); ++i) f(i);
  }
}

std::uint32_t zeroer(const TraversalPlan& plan, std::uint32_t i) {
  std::uint32_t t = 0;
  while (i >= plan.share_edge[t + 1]) ++t;
  return t;
}

// The rule that makes any thread count give one thread's bits: two blocks of different threads
// that write one particle run in color order (the later waits for the earlier's thread), and a
// block writing a particle another thread zeroes waits for that thread.
class PlanTraversalOfSizes : public ::testing::TestWithParam<double> {};

TEST_P(PlanTraversalOfSizes, BlocksSharingAParticleWithAnotherThreadWaitForItAndEveryBlockRunsOnce) {
  const Scene s(GetParam());
  for (int threads : {2, 3, 4}) {
    const TraversalPlan plan = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), threads);
    ASSERT_TRUE(plan.split);
    // Per color and block: its thread and its step.
    std::array<std::vector<const TraversalPlan::Step*>, kColors> step_of;
    std::array<std::vector<std::uint32_t>, kColors> thread_of;
    for (int color = 0; color < kColors; ++color) {
      const auto c = static_cast<std::size_t>(color);
      step_of[c].assign(s.c.bins.blocks_of_color[c].size(), nullptr);
      thread_of[c].assign(step_of[c].size(), 0);
      for (std::uint32_t t = 0; t < static_cast<std::uint32_t>(threads); ++t)
        for (std::uint32_t k = plan.color_start[t][c]; k < plan.color_start[t][c + 1]; ++k) {
          const auto& step = plan.steps[t][k];
          ASSERT_EQ(step_of[c][step.block], nullptr) << "block run twice";
          step_of[c][step.block] = &step;
          thread_of[c][step.block] = t;
        }
      for (const auto* st : step_of[c]) ASSERT_NE(st, nullptr) << "block never run";
    }
    auto waits_for = [](const TraversalPlan::Step& st, std::uint32_t u) { return st.wait_first <= u && u < st.wait_end; };
    // Writers of each particle: (color, block).
    std::vector<std::vector<std::pair<int, std::uint32_t>>> writers(s.particles());
    for (int color = 0; color < kColors; ++color)
      for (std::uint32_t b = 0; b < step_of[static_cast<std::size_t>(color)].size(); ++b)
        for_each_written(s, s.c.bins.blocks_of_color[static_cast<std::size_t>(color)][b],
                         [&](std::uint32_t i) { writers[i].push_back({color, b}); });
    int boundary = 0, interior = 0, early_writes = 0, swappable = 0;
    for (std::uint32_t i = 0; i < s.particles(); ++i) {
      for (const auto& [cb, bb] : writers[i]) {
        const auto& later = *step_of[static_cast<std::size_t>(cb)][bb];
        const std::uint32_t tb = thread_of[static_cast<std::size_t>(cb)][bb];
        if (zeroer(plan, i) != tb && !waits_for(later, zeroer(plan, i))) ++early_writes;
        for (const auto& [ca, ba] : writers[i]) {
          const std::uint32_t ta = thread_of[static_cast<std::size_t>(ca)][ba];
          if (ca < cb && ta != tb && !waits_for(later, ta)) ++swappable;
        }
      }
    }
    EXPECT_EQ(early_writes, 0) << "blocks writing a particle before its thread zeroed it, " << threads << " threads";
    EXPECT_EQ(swappable, 0) << "pairs of blocks that may run out of color order, " << threads << " threads";
    for (int color = 0; color < kColors; ++color)
      for (const auto* st : step_of[static_cast<std::size_t>(color)]) (st->wait_first < st->wait_end ? boundary : interior)++;
    // Threads own slabs: of equal grains, most blocks are inside one (large grains reach
    // across more blocks, and this cloud has few).
    if (GetParam() == 1.0) {
      EXPECT_GT(interior, 2 * boundary) << threads << " threads";
    }
    EXPECT_GT(boundary, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(SizeRatios, PlanTraversalOfSizes, ::testing::Values(1.0, 4.0, 10.0));

TEST(WaitingPatience, ThreadsThatMayShareACoreYieldSoonAndThreadsWithCoresOfTheirOwnSpinLonger) {
  // Bound threads: one place each, or fewer places than threads.
  EXPECT_EQ(waiting_patience(2, 1, 2, true), kOwnCorePatience);
  EXPECT_EQ(waiting_patience(4, 8, 2, true), kSharedCorePatience);
  // Unbound: the CPUs the process may run on.
  EXPECT_EQ(waiting_patience(2, 2, 1, false), kOwnCorePatience);
  EXPECT_EQ(waiting_patience(4, 2, 4, false), kSharedCorePatience);
  EXPECT_EQ(waiting_patience(2, 1, 1, false), kSharedCorePatience);  // a rank bound to one core
  EXPECT_LT(kSharedCorePatience, kOwnCorePatience);
  // This process: more threads than any machine has CPUs share cores.
  EXPECT_EQ(waiting_patience(1 << 20), kSharedCorePatience);
}

// A share's edges fall between blocks: each thread's blocks cover exactly its share of the
// particles, the shares tile them, and each is within a block's work of an equal share.
TEST(PlanTraversal, EachThreadsBlocksLieInItsShareAndTheSharesAreEqualToWithinABlock) {
  const Scene s;
  auto work = [&](std::uint32_t i) { return std::uint64_t{1} + s.pairs.row_start[i + 1] - s.pairs.row_start[i]; };
  std::uint64_t total = 0;
  for (std::uint32_t i = 0; i < s.particles(); ++i) total += work(i);
  for (int threads : {2, 3, 4}) {
    const TraversalPlan plan = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), threads);
    ASSERT_TRUE(plan.split);
    ASSERT_EQ(plan.share_edge.size(), static_cast<std::size_t>(threads) + 1);
    EXPECT_EQ(plan.share_edge.front(), 0u);
    EXPECT_EQ(plan.share_edge.back(), s.particles());
    std::uint64_t largest_block = 0;
    for (std::size_t t = 0; t < plan.steps.size(); ++t) {
      std::uint64_t share = 0;
      for (std::uint32_t i = plan.share_edge[t]; i < plan.share_edge[t + 1]; ++i) share += work(i);
      for (int color = 0; color < kColors; ++color)
        for (std::uint32_t k = plan.color_start[t][static_cast<std::size_t>(color)];
             k < plan.color_start[t][static_cast<std::size_t>(color) + 1]; ++k) {
          const auto& block = s.c.bins.blocks_of_color[static_cast<std::size_t>(color)][plan.steps[t][k].block];
          std::uint64_t bw = 0;
          for (std::uint32_t ci = block.first; ci < block.last; ++ci) {
            const int c = s.c.bins.cells[ci];
            for (std::uint32_t i = s.c.bins.begin(c); i < s.c.bins.end(c); ++i) {
              bw += work(i);
              EXPECT_TRUE(i >= plan.share_edge[t] && i < plan.share_edge[t + 1]) << "thread " << t << ", particle " << i;
            }
          }
          largest_block = std::max(largest_block, bw);
        }
      EXPECT_NEAR(static_cast<double>(share), static_cast<double>(total) / threads, static_cast<double>(largest_block))
          << "thread " << t << " of " << threads;
    }
    EXPECT_GT(largest_block, 8u) << "blocks of several grains, or the test says nothing";
  }
}

// What a traversal did to each particle: the blocks that wrote it, in the order they did. Thread
// `slow` (if any) takes 100 µs more over each block, so that the others reach its boundary blocks
// early and must wait for it.
struct Recorder {
  const Scene& s;
  std::vector<std::vector<std::uint32_t>>& log;  // per particle: writer blocks' first cells
  const std::vector<int>& owner;                 // per block's first cell: the thread that owns it
  int slow;
  void block(const CellBinning::Block& b) {
    const int me = omp_get_thread_num();
    const double delay = me == slow && me == owner[b.first] ? 100e-6 : 0.0;
    for (const double until = omp_get_wtime() + delay; omp_get_wtime() < until;) {
    }
    for_each_written(s, b, [&](std::uint32_t i) { log[i].push_back(b.first); });
  }
  void color_done() {}
};

// Per block, by its first cell: the thread whose steps hold it.
std::vector<int> block_owners(const Scene& s, const TraversalPlan& plan) {
  std::vector<int> owner(s.c.bins.cells.size(), 0);
  for (std::size_t t = 0; t < plan.steps.size(); ++t)
    for (int color = 0; color < kColors; ++color)
      for (std::uint32_t k = plan.color_start[t][static_cast<std::size_t>(color)];
           k < plan.color_start[t][static_cast<std::size_t>(color) + 1]; ++k)
        owner[s.c.bins.blocks_of_color[static_cast<std::size_t>(color)][plan.steps[t][k].block].first] = static_cast<int>(t);
  return owner;
}

// Two to four threads on any machine (the plan asks for them), one of them slow or none: each
// particle's writers come in the order one thread gives them, and before() covers each particle
// once. Run under TSan, a write by two threads at once would be reported here.
class TraversalWithSlowThread : public ::testing::TestWithParam<int> {};

TEST_P(TraversalWithSlowThread, EachParticleIsWrittenInTheOrderOfOneThread) {
  const Scene s;
  const int slow = GetParam();
  auto run = [&](int threads, std::vector<int>& zeroed) {
    const TraversalPlan plan = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), threads);
    const std::vector<int> owner = block_owners(s, plan);
    std::vector<std::vector<std::uint32_t>> log(s.particles());
    zeroed.assign(s.particles(), 0);
    for_each_block_colored(
        s.c.bins, plan, [&] { return Recorder{s, log, owner, slow}; },
        [&](std::uint32_t first, std::uint32_t last) {
          for (std::uint32_t i = first; i < last; ++i) ++zeroed[i];
        });
    return log;
  };
  std::vector<int> zeroed;
  const auto one = run(1, zeroed);
  for (int threads : {2, 3, 4}) {
    const auto many = run(threads, zeroed);
    for (std::uint32_t i = 0; i < s.particles(); ++i) {
      ASSERT_EQ(many[i], one[i]) << "particle " << i << ", " << threads << " threads";
      ASSERT_EQ(zeroed[i], 1) << "particle " << i;
    }
  }
}

// The tail (the next step's kick-drift) sees each grain of a share once, after the last of its
// writers, with one thread slow or none: a grain only its thread's blocks write as soon as that
// thread is done, the others once every thread is. Under TSan a tail racing a writer is reported.
TEST_P(TraversalWithSlowThread, TheTailSeesEachGrainOnceAfterEveryOneOfItsWriters) {
  const Scene s;
  const int slow = GetParam();
  for (int threads : {2, 3, 4}) {
    const TraversalPlan plan = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), threads);
    ASSERT_TRUE(plan.split);
    const std::vector<int> owner = block_owners(s, plan);
    std::vector<std::vector<std::uint32_t>> log(s.particles());
    std::vector<int> tails(s.particles(), 0);
    std::vector<std::size_t> writes_seen(s.particles(), 0);
    const ThreadTail tail = [&](std::uint32_t first, std::uint32_t last, std::span<const std::uint8_t> flags, bool shared) {
      for (std::uint32_t i = first; i < last; ++i) {
        if ((flags[i] != 0) != shared) continue;
        ++tails[i];
        writes_seen[i] = log[i].size();
      }
    };
    for_each_block_colored(
        s.c.bins, plan, [&] { return Recorder{s, log, owner, slow}; }, [](std::uint32_t, std::uint32_t) {}, nullptr,
        &tail);
    std::size_t shared = 0;
    for (std::uint32_t i = 0; i < s.particles(); ++i) {
      ASSERT_EQ(tails[i], 1) << "particle " << i << ", " << threads << " threads";
      ASSERT_EQ(writes_seen[i], log[i].size()) << "particle " << i << ": a writer came after the tail";
      shared += plan.shared[i];
    }
    EXPECT_GT(shared, 0u) << "the shares border each other";
    EXPECT_LT(shared, s.particles()) << "most grains are their thread's alone";
  }
}

INSTANTIATE_TEST_SUITE_P(SlowThread, TraversalWithSlowThread, ::testing::Values(-1, 0, 1));

// A rank computing while its ghosts travel (the particles from first_ghost on stand for them): the
// blocks run before the ghosts are in touch none of them, and each particle's writers still come
// in color order, as a traversal with the ghosts in from the start gives them.
struct WriterLog {
  const Scene& s;
  std::vector<std::vector<std::uint32_t>>& log;  // per particle: writer blocks' first cells
  const bool& ghosts_in;
  std::uint32_t first_ghost;
  std::uint32_t& ghost_reads_too_early;
  void block(const CellBinning::Block& b) {
    for_each_written(s, b, [&](std::uint32_t i) {
      if (i >= first_ghost && !ghosts_in) ++ghost_reads_too_early;
      log[i].push_back(b.first);
    });
  }
  void color_done() {}
};

TEST(GhostWaits, BlocksRunBeforeTheGhostsArriveTouchNoGhostAndKeepEachParticlesColorOrder) {
  const Scene s;
  std::vector<std::vector<std::uint32_t>> in_order(s.particles());
  bool all_in = true;
  std::uint32_t early_reads = 0;
  const TraversalPlan one = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), 1);
  for_each_block_colored(s.c.bins, one, [&] { return WriterLog{s, in_order, all_in, s.particles(), early_reads}; },
                         [](std::uint32_t, std::uint32_t) {});
  // Ghosts at the far end of the storage order (as a rank's are, after its own grains), or none.
  for (const double owned_fraction : {0.7, 0.95, 1.0}) {
    SCOPED_TRACE(owned_fraction);
    const auto first_ghost = static_cast<std::uint32_t>(owned_fraction * s.particles());
    const GhostWaits waits = plan_ghost_waits(s.c.bins, s.pairs, s.particles(), first_ghost);
    std::size_t blocks = 0;
    for (const auto& b : s.c.bins.blocks_of_color) blocks += b.size();
    EXPECT_EQ(waits.early_blocks + waits.late_blocks, blocks);
    if (owned_fraction < 1.0) {
      EXPECT_GT(waits.late_blocks, 0u);
    } else {
      EXPECT_EQ(waits.late_blocks, 0u);
    }
    EXPECT_GT(waits.early_blocks, blocks / 4) << "most of a rank's blocks need no ghost";
    // The messages take three polls to come in.
    std::vector<std::vector<std::uint32_t>> log(s.particles());
    bool in = false;
    int polls = 0, finishes = 0, befores = 0;
    std::uint32_t too_early = 0;
    for_each_block_around_ghosts(
        s.c.bins, waits, s.particles(), [&] { return WriterLog{s, log, in, first_ghost, too_early}; },
        [&](std::uint32_t first, std::uint32_t last) {
          ++befores;
          EXPECT_EQ(first, 0u);
          EXPECT_EQ(last, s.particles());
        },
        [&] { return ++polls >= 3; },
        [&] {
          ++finishes;
          in = true;
        });
    EXPECT_EQ(too_early, 0u) << "a block read a ghost before the ghosts were in";
    EXPECT_EQ(befores, 1);
    EXPECT_EQ(finishes, 1);
    EXPECT_EQ(polls, std::min<int>(3, static_cast<int>(waits.early_blocks))) << "no poll once the ghosts are in";
    for (std::uint32_t i = 0; i < s.particles(); ++i) ASSERT_EQ(log[i], in_order[i]) << "particle " << i;
  }
}

// Several threads a rank while the ghosts travel: a traversal of the early blocks' plan, the
// ghosts written in, then one of the late blocks' plan. No early block touches a ghost, every
// block runs once, before() covers each particle once, and each particle's writers come in the
// order of one thread's traversal with the ghosts in from the start. Under TSan, a write by two
// threads at once would be reported here.
TEST(GhostWaits, SeveralThreadsRunTheEarlyBlocksThenTheLateOnesInOneThreadsOrder) {
  const Scene s;
  std::vector<std::vector<std::uint32_t>> in_order(s.particles());
  bool all_in = true;
  std::uint32_t unused = 0;
  const TraversalPlan one = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), 1);
  for_each_block_colored(s.c.bins, one, [&] { return WriterLog{s, in_order, all_in, s.particles(), unused}; },
                         [](std::uint32_t, std::uint32_t) {});
  const auto first_ghost = static_cast<std::uint32_t>(0.8 * s.particles());
  const GhostWaits waits = plan_ghost_waits(s.c.bins, s.pairs, s.particles(), first_ghost);
  ASSERT_GT(waits.late_blocks, 0u);
  for (int threads : {2, 3, 4}) {
    SCOPED_TRACE(threads);
    const TraversalPlan plan = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), threads);
    ASSERT_TRUE(plan.split);
    const TraversalPlan early = ghost_phase_plan(plan, waits, false), late = ghost_phase_plan(plan, waits, true);
    std::size_t early_steps = 0, late_steps = 0, all_steps = 0;
    for (std::size_t t = 0; t < plan.steps.size(); ++t) {
      early_steps += early.steps[t].size();
      late_steps += late.steps[t].size();
      all_steps += plan.steps[t].size();
    }
    EXPECT_EQ(early_steps, waits.early_blocks);
    EXPECT_EQ(late_steps, waits.late_blocks);
    EXPECT_EQ(early_steps + late_steps, all_steps);
    std::vector<std::vector<std::uint32_t>> log(s.particles());
    std::vector<int> zeroed(s.particles(), 0);
    bool in = false;
    std::uint32_t too_early = 0;
    auto make = [&] { return WriterLog{s, log, in, first_ghost, too_early}; };
    for_each_block_colored(s.c.bins, early, make, [&](std::uint32_t first, std::uint32_t last) {
      for (std::uint32_t i = first; i < last; ++i) ++zeroed[i];
    });
    in = true;  // the ghosts are written in between the two traversals, outside the threads' region
    for_each_block_colored(s.c.bins, late, make, [](std::uint32_t, std::uint32_t) {});
    EXPECT_EQ(too_early, 0u) << "an early block read a ghost";
    for (std::uint32_t i = 0; i < s.particles(); ++i) {
      ASSERT_EQ(zeroed[i], 1) << "particle " << i;
      ASSERT_EQ(log[i], in_order[i]) << "particle " << i;
    }
  }
  const TraversalPlan unsplit = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), 1);
  EXPECT_THROW(ghost_phase_plan(unsplit, waits, false), std::logic_error);
}

}  // namespace
}  // namespace sable
