// The partition of the block graph: every block has an owner, METIS balances the work to within
// its 3 % tolerance, the same input gives the same map, and work concentrated
// in one corner moves the boundaries there. Serial (METIS on one process): runs on every rank alike.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sable/core/error.hpp"
#include "sable/parallel/decomposition.hpp"

namespace sable {
namespace {

std::vector<double> work_per_part(const std::vector<int>& map, const std::vector<std::int64_t>& work, int parts) {
  std::vector<double> w(static_cast<std::size_t>(parts), 0.0);
  for (std::size_t b = 0; b < map.size(); ++b) w[static_cast<std::size_t>(map[b])] += static_cast<double>(work[b] + 1);
  return w;
}

TEST(Partition, UniformWorkIsSplitEvenlyAmongParts) {
  const std::array<int, 3> blocks{8, 8, 8}, cells{16, 16, 16};
  const std::vector<std::int64_t> work(512, 10);
  for (int parts : {2, 3, 4, 7}) {
    const auto map = partition_blocks(blocks, cells, 2, work, parts);
    ASSERT_EQ(map.size(), 512u);
    for (int r : map) ASSERT_TRUE(r >= 0 && r < parts);
    const auto w = work_per_part(map, work, parts);
    const double mean = std::accumulate(w.begin(), w.end(), 0.0) / parts;
    // METIS' 3 % tolerance, and a block (11 of 512 × 11 / parts) of the mean for the rounding.
    EXPECT_LE(*std::max_element(w.begin(), w.end()) / mean, 1.03 + parts / 512.0) << parts << " parts";
    EXPECT_GT(*std::min_element(w.begin(), w.end()), 0.0);
  }
}

TEST(Partition, WorkBeyondMetisIntegersIsStillSplitEvenly) {
  // 512 blocks of 1e8 units (a billion-grain run's blocks hold about that): the totals overflow
  // METIS' 32-bit weights unless scaled.
  const std::array<int, 3> blocks{8, 8, 8}, cells{64, 64, 64};
  const std::vector<std::int64_t> work(512, 100'000'000);
  const auto map = partition_blocks(blocks, cells, 8, work, 4);
  std::vector<int> count(4, 0);
  for (int r : map) {
    ASSERT_TRUE(r >= 0 && r < 4);
    ++count[static_cast<std::size_t>(r)];
  }
  for (int c : count) EXPECT_NEAR(c, 128, 5);
}

TEST(Partition, SameInputGivesTheSameMap) {
  const std::array<int, 3> blocks{6, 5, 4}, cells{12, 10, 8};
  std::vector<std::int64_t> work(120);
  for (std::size_t b = 0; b < work.size(); ++b) work[b] = static_cast<std::int64_t>((b * 7919) % 23);
  EXPECT_EQ(partition_blocks(blocks, cells, 2, work, 4), partition_blocks(blocks, cells, 2, work, 4));
}

TEST(Partition, WorkInACornerGetsMostOfTheParts) {
  // All grains in the 2 × 2 × 2 blocks of one corner: the other parts must share those few blocks.
  const std::array<int, 3> blocks{8, 8, 8}, cells{8, 8, 8};
  std::vector<std::int64_t> work(512, 0);
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) work[static_cast<std::size_t>(x + 8 * (y + 8 * z))] = 1000;
  const auto map = partition_blocks(blocks, cells, 1, work, 4);
  std::vector<int> corner_owners;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) corner_owners.push_back(map[static_cast<std::size_t>(x + 8 * (y + 8 * z))]);
  std::sort(corner_owners.begin(), corner_owners.end());
  corner_owners.erase(std::unique(corner_owners.begin(), corner_owners.end()), corner_owners.end());
  EXPECT_GE(corner_owners.size(), 3u) << "the loaded corner is shared by at least three of four parts";
}

TEST(Decomposition, BlocksCoverTheGridAndCellsMapToTheirBlock) {
  const CellGrid grid({0, 0, 0}, {0.1, 0.05, 0.03}, 0.01);
  const Decomposition d(grid, 4, 2);
  const auto dims = grid.dims();
  EXPECT_EQ(d.block_dims()[0], (dims[0] + 1) / 2);
  EXPECT_EQ(d.block_of_cell(grid.index(0, 0, 0)), 0);
  EXPECT_EQ(d.block_of_cell(grid.index(1, 1, 1)), 0);
  EXPECT_EQ(d.block_of_cell(grid.index(2, 0, 0)), 1);
  EXPECT_EQ(d.block_of_cell(grid.index(dims[0] - 1, dims[1] - 1, dims[2] - 1)), static_cast<int>(d.blocks()) - 1);
}

TEST(Partition, TargetSharesGiveEachPartItsFractionOfTheWork) {
  // As for ranks of different speeds (sim/speed_balance.hpp): one part a quarter, one three quarters.
  const std::array<int, 3> blocks{8, 8, 8}, cells{16, 16, 16};
  const std::vector<std::int64_t> work(512, 10);
  for (const std::vector<double>& shares : {std::vector<double>{1.0, 3.0}, std::vector<double>{0.5, 0.2, 0.3}}) {
    const int parts = static_cast<int>(shares.size());
    const auto map = partition_blocks(blocks, cells, 2, work, parts, shares);
    const auto w = work_per_part(map, work, parts);
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    const double share_total = std::accumulate(shares.begin(), shares.end(), 0.0);
    for (int r = 0; r < parts; ++r) {
      const double wanted = shares[static_cast<std::size_t>(r)] / share_total;
      EXPECT_NEAR(w[static_cast<std::size_t>(r)] / total, wanted, 0.05 * wanted) << "part " << r;
    }
  }
}

TEST(Partition, SharesThatAreNotPositiveAreRefused) {
  EXPECT_THROW(normalized_shares(std::vector<double>{1.0, 0.0}, 2), RunError);
  EXPECT_THROW(normalized_shares(std::vector<double>{1.0, std::nan("")}, 2), RunError);
  EXPECT_EQ(normalized_shares(std::vector<double>{1.0}, 2), (std::vector<double>{0.5, 0.5})) << "one a part, or equal";
  EXPECT_EQ(normalized_shares(std::vector<double>{1.0, 3.0}, 2), (std::vector<double>{0.25, 0.75}));
}

TEST(Decomposition, ImbalanceIsLargestOverMeanWork) {
  const CellGrid grid({0, 0, 0}, {0.04, 0.01, 0.01}, 0.01);  // 4 × 1 × 1 cells
  Decomposition d(grid, 2, 1);
  d.partition({1, 1, 1, 1}, Comm::self());  // one rank: no METIS, everything on rank 0
  EXPECT_DOUBLE_EQ(d.imbalance({3, 1, 0, 0}), 2.0 * 4.0 / 4.0);
}

TEST(Decomposition, ImbalanceIsAgainstEachRanksShare) {
  const CellGrid grid({0, 0, 0}, {0.04, 0.01, 0.01}, 0.01);  // 4 × 1 × 1 cells, one a block
  Decomposition d(grid, 2, 1);
  d.partition({1, 1, 1, 3}, Comm::self(), std::vector<double>{0.5, 0.5});
  const double even = d.imbalance({1, 1, 1, 3});
  d.partition({1, 1, 1, 3}, Comm::self(), std::vector<double>{1.0, 3.0});
  ASSERT_EQ(d.shares(), (std::vector<double>{0.25, 0.75}));
  // Whatever map METIS made: the largest of each rank's work over its share of the total.
  std::vector<double> w(2, 0.0);
  for (std::size_t b = 0; b < 4; ++b) w[static_cast<std::size_t>(d.owners()[b])] += (b == 3 ? 3.0 : 1.0);
  EXPECT_DOUBLE_EQ(d.imbalance({1, 1, 1, 3}), std::max(w[0] / (0.25 * 6.0), w[1] / (0.75 * 6.0)));
  EXPECT_GE(even, 1.0);
}

TEST(Decomposition, BlocksAreAtLeastThirtyTwoPerRankAndEightThousandInAll) {
  for (const std::int64_t cells : {std::int64_t{1}, std::int64_t{500}, std::int64_t{70'000}, std::int64_t{1} << 30})
    for (const int ranks : {1, 2, 64, 4096}) {
      const int e = partition_block_edge(cells, ranks);
      ASSERT_GE(e, 1);
      const double blocks = static_cast<double>(cells) / (static_cast<double>(e) * e * e);
      if (e > 1) {
        EXPECT_GE(blocks, kBlocksPerRank * ranks) << cells << " cells, " << ranks << " ranks";
        EXPECT_GE(blocks, kLeastBlocks) << cells << " cells, " << ranks << " ranks";
        // One cell more per edge would be too coarse: the edge is the largest that keeps both floors.
        const double coarser = static_cast<double>(cells) / (static_cast<double>(e + 1) * (e + 1) * (e + 1));
        EXPECT_LT(coarser, std::max(kBlocksPerRank * ranks, kLeastBlocks));
      }
    }
}

// Cells of part `rank` next to (26 neighbours) a loaded cell of another part: the ghosts it receives.
std::int64_t ghost_cells(const CellGrid& grid, const Decomposition& d, int loaded_layers) {
  const auto n = grid.dims();
  std::int64_t ghosts = 0;
  for (int z = 0; z < loaded_layers; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        const int owner = d.owner_of_cell(grid.index(x, y, z));
        std::vector<int> to;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (!grid.contains(x + dx, y + dy, z + dz) || z + dz >= loaded_layers) continue;
              const int r = d.owner_of_cell(grid.index(x + dx, y + dy, z + dz));
              if (r != owner && std::find(to.begin(), to.end(), r) == to.end()) to.push_back(r);
            }
        ghosts += static_cast<std::int64_t>(to.size());
      }
  return ghosts;
}

TEST(Decomposition, TwoRanksSplitASettledLayerNearlyAlongAPlane) {
  // The strong-scaling scene's geometry: 54 × 54 × 24 cells, grains in the lowest 7 layers (the
  // beads tiled 3 × 3 under gravity), uniform work there, 2 ranks. A plane through the middle
  // sends each side one layer of 54 × 7 cells. Blocks of 10 cells (the rule before session 14)
  // cut in steps and sent 1.19 times that, 1.37 times once the cut's cost counted the grains at
  // the faces; blocks of 2 cells with that cost send 1.04 times (1.25 with faces alone, which
  // counted a cut through the empty space above the grains as dearly as one through them).
  const CellGrid grid({0, 0, 0}, {0.184, 0.184, 0.082}, 0.184 / 54.0 * (1.0 - 1e-9));
  ASSERT_EQ(grid.dims()[0], 54);
  Decomposition d(grid, 2);
  const int layers = 7;
  std::vector<std::int64_t> work(d.blocks(), 0);
  for (int z = 0; z < layers; ++z)
    for (int y = 0; y < 54; ++y)
      for (int x = 0; x < 54; ++x) work[static_cast<std::size_t>(d.block_of_cell(grid.index(x, y, z)))] += 5;
  d.partition(work, Comm::self());
  EXPECT_LT(d.imbalance(work), 1.03);  // METIS' 3 % tolerance
  const double plane = 2.0 * 54 * layers;
  EXPECT_LT(static_cast<double>(ghost_cells(grid, d, layers)), 1.15 * plane);
}

TEST(Decomposition, TwoRanksShareAFreshlyLoadedLayerUnderEmptySpaceEvenly) {
  // The 3600 beads' scene: 18 × 18 × 24 cells of 3.6 mm, grains in the lowest 8 layers, one unit
  // of work per cell (the grains just loaded: no contacts counted yet), blocks of one cell. When
  // an empty block weighed a unit too, the empty space was a fifth of what METIS balanced and one
  // rank got 1.76 times the mean work (sable on two ranks ran the beads at 0.6 of its speed).
  const CellGrid grid({-0.002, -0.002, -0.002}, {0.062, 0.062, 0.08}, 0.0034);
  ASSERT_EQ(grid.dims()[0], 18);
  Decomposition d(grid, 2);
  const int layers = 8;
  std::vector<std::int64_t> work(d.blocks(), 0);
  for (int z = 0; z < layers; ++z)
    for (int y = 0; y < grid.dims()[1]; ++y)
      for (int x = 0; x < grid.dims()[0]; ++x) work[static_cast<std::size_t>(d.block_of_cell(grid.index(x, y, z)))] += 1;
  d.partition(work, Comm::self());
  EXPECT_LT(d.imbalance(work), 1.05);
}

}  // namespace
}  // namespace sable
