// The partition of the block graph: every block has an owner, METIS balances the work within
// its tolerance, the same input gives the same map, and work concentrated in one corner moves
// the boundaries there. Serial (METIS on one process): runs on every rank alike.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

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
    EXPECT_LT(*std::max_element(w.begin(), w.end()) / mean, 1.05) << parts << " parts";  // METIS' default 3 % + a block
    EXPECT_GT(*std::min_element(w.begin(), w.end()), 0.0);
  }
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

TEST(Decomposition, ImbalanceIsLargestOverMeanWork) {
  const CellGrid grid({0, 0, 0}, {0.04, 0.01, 0.01}, 0.01);  // 4 × 1 × 1 cells
  Decomposition d(grid, 2, 1);
  d.partition({1, 1, 1, 1}, Comm::self());  // one rank: no METIS, everything on rank 0
  EXPECT_DOUBLE_EQ(d.imbalance({3, 1, 0, 0}), 2.0 * 4.0 / 4.0);
}

}  // namespace
}  // namespace sable
