#include <gtest/gtest.h>

#include <omp.h>

#include <array>
#include <cstdint>
#include <numeric>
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
    for (const std::vector<double>& fractions : {std::vector<double>{}, std::vector<double>(threads, 1.0)}) {
      std::vector<double> f = fractions;
      if (!f.empty()) f[0] = 3.0;  // an uneven split
      const TraversalPlan plan = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), threads, f);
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
}

INSTANTIATE_TEST_SUITE_P(SizeRatios, PlanTraversalOfSizes, ::testing::Values(1.0, 4.0, 10.0));

TEST(PlanTraversal, SharesFollowTheGivenFractionsOfTheWork) {
  const Scene s;
  std::uint64_t total = 0;
  for (std::uint32_t i = 0; i < s.particles(); ++i) total += 1 + s.pairs.row_start[i + 1] - s.pairs.row_start[i];
  const std::vector<double> fractions{3.0, 1.0};
  const TraversalPlan plan = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), 2, fractions);
  ASSERT_EQ(plan.share_work.size(), 2u);
  EXPECT_EQ(plan.share_work[0] + plan.share_work[1], total);
  std::uint32_t widest = 0;  // the most work one grain can move across an edge
  for (std::uint32_t i = 0; i < s.particles(); ++i) widest = std::max(widest, 1 + s.pairs.row_start[i + 1] - s.pairs.row_start[i]);
  EXPECT_NEAR(static_cast<double>(plan.share_work[0]), 0.75 * static_cast<double>(total), widest);
  EXPECT_EQ(plan.share_edge.front(), 0u);
  EXPECT_EQ(plan.share_edge.back(), s.particles());
}

TEST(NextShareFractions, AThreadTwiceAsFastMovesHalfwayToTwiceTheWork) {
  TraversalPlan plan;
  plan.threads = 2;
  plan.split = true;
  plan.share_work = {100, 100};
  const std::vector<double> busy{1.0, 2.0};  // thread 0 did its 100 in half the time
  const std::vector<double> f = next_share_fractions(plan, busy);
  ASSERT_EQ(f.size(), 2u);
  // Speeds 100 and 50: 2/3 and 1/3, averaged with the last 1/2 and 1/2.
  EXPECT_DOUBLE_EQ(f[0], 0.5 * 0.5 + 0.5 * 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(f[1], 0.5 * 0.5 + 0.5 * 1.0 / 3.0);
  // Nothing measured: equal shares.
  EXPECT_EQ(next_share_fractions(plan, std::vector<double>{0.0, 1.0}), (std::vector<double>{0.5, 0.5}));
}

// What a traversal did to each particle: the blocks that wrote it, in the order they did.
struct Recorder {
  const Scene& s;
  std::vector<std::vector<std::uint32_t>>& log;  // per particle: writer blocks' first cells
  void block(const CellBinning::Block& b) { for_each_written(s, b, [&](std::uint32_t i) { log[i].push_back(b.first); }); }
  void color_done() {}
};

// Four threads on any machine (the plan asks for them): each particle's writers come in the order
// one thread gives them, and before() covers each particle once. Run under TSan, a write by two
// threads at once would be reported here.
TEST(ColoredTraversal, EachParticleIsWrittenInTheOrderOfOneThread) {
  const Scene s;
  auto run = [&](int threads, std::vector<int>& zeroed) {
    const TraversalPlan plan = plan_traversal(s.c.bins, s.pairs, s.walls, s.particles(), threads);
    std::vector<std::vector<std::uint32_t>> log(s.particles());
    zeroed.assign(s.particles(), 0);
    const std::vector<double> busy = for_each_block_colored(
        s.c.bins, plan, [&] { return Recorder{s, log}; },
        [&](std::uint32_t first, std::uint32_t last) {
          for (std::uint32_t i = first; i < last; ++i) ++zeroed[i];
        });
    EXPECT_EQ(busy.size(), threads > 1 ? static_cast<std::size_t>(threads) : 0u);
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

}  // namespace
}  // namespace sable
