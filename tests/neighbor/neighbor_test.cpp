#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>
#include <utility>
#include <vector>

#include "sable/core/random.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/verlet_list.hpp"
#include "support/cloud.hpp"

namespace sable {
namespace {

using test::Cloud;
using test::make_cloud;

std::set<std::pair<std::int64_t, std::int64_t>> pairs_by_id(const Cloud& c, const PairList& list) {
  std::set<std::pair<std::int64_t, std::int64_t>> s;
  for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const auto a = c.p.id[i], b = c.p.id[list.partner[k]];
      EXPECT_TRUE(s.insert({std::min(a, b), std::max(a, b)}).second) << "pair listed twice";
    }
  return s;
}

class PairListVsBruteForce : public ::testing::TestWithParam<double> {};

TEST_P(PairListVsBruteForce, ListsExactlyThePairsWithinReach) {
  const double ratio = GetParam(), reach = 2e-4;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Cloud c = make_cloud(1500, 5e-4, ratio, 0.03, reach, seed);
    const PairList list = build_pair_list(c.grid, c.bins, c.p, c.p.size(), c.range, 0);
    std::set<std::pair<std::int64_t, std::int64_t>> brute;
    for (std::size_t i = 0; i < c.p.size(); ++i)
      for (std::size_t j = i + 1; j < c.p.size(); ++j) {
        const double cut = c.p.radius[i] + c.p.radius[j] + reach;
        if (norm2(c.p.position[i] - c.p.position[j]) < cut * cut)
          brute.insert({std::min(c.p.id[i], c.p.id[j]), std::max(c.p.id[i], c.p.id[j])});
      }
    EXPECT_FALSE(brute.empty());
    EXPECT_EQ(pairs_by_id(c, list), brute) << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(SizeRatios, PairListVsBruteForce, ::testing::Values(1.0, 1.07, 3.0, 10.0));

TEST(CellColoring, FootprintsOfSameColorBlocksAreDisjointOnEveryGrid) {
  // Brute force on small grids of every shape: a cell writes the cube of `span` cells around it (a
  // superset of the half stencil); blocks whose edges are all ≥ 2 span (each axis its own) of one
  // color never write the same cell.
  for (int span = 1; span <= 3; ++span) {
    const int m = 2 * span;
    const std::vector<std::array<int, 3>> edge_sets = {{m, m, m}, {m + 1, m + 1, m + 1}, {2 * m, m, m}, {m, 2 * m, 4 * m}};
    for (const auto& edges : edge_sets)
      for (int nx = 1; nx <= 4 * edges[0] + 1; nx += edges[0] - 1)
        for (int ny = 1; ny <= 3 * edges[1]; ny += edges[1])
          for (int nz = 1; nz <= 3 * edges[2]; nz += edges[2] + 1) {
            CellGrid g({0, 0, 0}, {nx * 1.0, ny * 1.0, nz * 1.0}, 1.0);
            g.set_block_edges(edges);
            std::vector<std::vector<int>> owner(kColors, std::vector<int>(g.cells(), -1));
            for (int c = 0; c < static_cast<int>(g.cells()); ++c) {
              const auto cc = g.coords_of(c);
              const int color = g.block_color(c);
              const int block = cc[0] / edges[0] + 1000 * (cc[1] / edges[1]) + 1000000 * (cc[2] / edges[2]);
              for (int dz = -span; dz <= span; ++dz)
                for (int dy = -span; dy <= span; ++dy)
                  for (int dx = -span; dx <= span; ++dx) {
                    if (!g.contains(cc[0] + dx, cc[1] + dy, cc[2] + dz)) continue;
                    int& o = owner[static_cast<std::size_t>(color)][static_cast<std::size_t>(
                        g.index(cc[0] + dx, cc[1] + dy, cc[2] + dz))];
                    EXPECT_TRUE(o == -1 || o == block)
                        << "blocks " << o << " and " << block << " of color " << color << " both write a cell (edges "
                        << edges[0] << " " << edges[1] << " " << edges[2] << ", span " << span << ")";
                    o = block;
                  }
            }
          }
  }
}

TEST(CellColoring, EightParityColorsOfSingleCellsWouldConflict) {
  // The trap of parallel-notes.md: with blocks of one cell, (0,0,0) and (2,0,0) share a parity
  // color and both write (1,1,0); blocks of two cells put them in different colors.
  CellGrid g({0, 0, 0}, {6, 6, 6}, 1.0);
  g.set_block_edge(1);
  EXPECT_EQ(g.block_color(g.index(0, 0, 0)), g.block_color(g.index(2, 0, 0)));
  g.set_block_edge(2);
  EXPECT_NE(g.block_color(g.index(0, 0, 0)), g.block_color(g.index(2, 0, 0)));
  EXPECT_EQ(g.block_color(g.index(0, 0, 0)), g.block_color(g.index(4, 0, 0)));
}

// A block of a color writes its particles and their partners; no other block of that color may.
void expect_no_particle_written_twice_in_a_color(const Cloud& c) {
  const PairList list = build_pair_list(c.grid, c.bins, c.p, c.p.size(), c.range, 0);
  for (int color = 0; color < kColors; ++color) {
    std::vector<long> writer(c.p.size(), -1);
    const auto& blocks = c.bins.blocks_of_color[static_cast<std::size_t>(color)];
    for (std::size_t b = 0; b < blocks.size(); ++b)
      for (std::uint32_t ci = blocks[b].first; ci < blocks[b].last; ++ci) {
        const int cell = c.bins.cells[ci];
        for (std::uint32_t i = c.bins.begin(cell); i < c.bins.end(cell); ++i) {
          auto write = [&](std::uint32_t q) {
            EXPECT_TRUE(writer[q] == -1 || writer[q] == static_cast<long>(b))
                << "particle " << q << " written by blocks " << writer[q] << " and " << b;
            writer[q] = static_cast<long>(b);
          };
          write(i);
          for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) write(list.partner[k]);
        }
      }
  }
}

class ColoringThroughTheLists : public ::testing::TestWithParam<double> {};

TEST_P(ColoringThroughTheLists, NoParticleIsWrittenByTwoBlocksOfOneColor) {
  const double reach = 3e-4;
  Cloud c = make_cloud(4000, 5e-4, GetParam(), 0.03, reach, 7);
  const int m = 2 * c.range.write_span();
  // Cubes of the least edge, then boxes longer along y and z (traversal_block_edges grows them).
  for (const std::array<int, 3> edges : {std::array<int, 3>{m, m, m}, std::array<int, 3>{m, 2 * m, 4 * m}}) {
    c.grid.set_block_edges(edges);
    c.p.permute(cell_order(c.grid, c.p, c.p.size()));
    c.bins = bin_sorted(c.grid, c.p, c.p.size());
    expect_no_particle_written_twice_in_a_color(c);
  }
}

INSTANTIATE_TEST_SUITE_P(SizeRatios, ColoringThroughTheLists, ::testing::Values(1.0, 4.0, 10.0));

TEST(SearchRange, ANarrowDistributionSearchesAsOneSize) {
  // The study's beads, 3.0 ± 0.1 mm: every grain small, the half stencil only.
  const SearchRange s = SearchRange::for_sizes(1.45e-3, 1.55e-3, 3e-4);
  EXPECT_TRUE(s.is_small(1.55e-3));
  EXPECT_EQ(s.write_span(), 1);
  EXPECT_EQ(s.span(1.45e-3), 1);
  EXPECT_DOUBLE_EQ(s.min_cell(), 2 * 1.55e-3 + 3e-4);
}

TEST(SearchRange, ASizeRatioOfTenKeepsCellsAtTheSmallGrains) {
  const SearchRange s = SearchRange::for_sizes(1e-4, 1e-3, 0.0);
  EXPECT_DOUBLE_EQ(s.min_cell(), 4e-4);  // 2 × (2 r_min), not 2 r_max = 2e-3
  EXPECT_TRUE(s.is_small(2e-4));
  EXPECT_FALSE(s.is_small(2.01e-4));
  EXPECT_EQ(s.span(1e-3), 5);  // (1e-3 + 1e-3) / 4e-4 cells
  EXPECT_EQ(s.span(1e-4), 3);  // a small grain may touch a large one 2.75 cells away
  EXPECT_EQ(s.write_span(), 5);
}

TEST(SearchRange, AVeryWideDistributionKeepsTheSearchWithinEightCells) {
  // 1:100: cells sized for twice the smallest grain would make the largest search 50 cells to each
  // side (101³ cells per rebuild); the cells grow instead.
  const SearchRange s = SearchRange::for_sizes(1e-5, 1e-3, 1e-5);
  EXPECT_LE(s.write_span(), SearchRange::kMaxSpan);
  EXPECT_GT(s.small_radius, 2e-5);
  EXPECT_LT(s.small_radius, 1e-3);
}

TEST(CellBinning, ParticlesAreSortedByCellInTraversalOrderThenId) {
  for (const double ratio : {2.0, 10.0}) {
    const Cloud c = make_cloud(2000, 5e-4, ratio, 0.02, 1e-4, 11);
    std::vector<int> rank(c.grid.cells());
    int next = 0;
    c.grid.for_each_cell_in_blocks([&](int cell, bool) { rank[static_cast<std::size_t>(cell)] = next++; });
    EXPECT_EQ(next, static_cast<int>(c.grid.cells()));
    for (std::size_t i = 1; i < c.p.size(); ++i) {
      const int a = rank[static_cast<std::size_t>(c.grid.index(c.p.position[i - 1]))];
      const int b = rank[static_cast<std::size_t>(c.grid.index(c.p.position[i]))];
      EXPECT_TRUE(a < b || (a == b && c.p.id[i - 1] < c.p.id[i]));
    }
  }
}

TEST(CellGrid, PointsOutsideOrNotANumberGoToBoundaryCells) {
  const CellGrid g({0, 0, 0}, {1, 1, 1}, 0.25);
  EXPECT_EQ(g.coords({-5, 0.5, 2}), (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(g.coords({std::nan(""), 0.0, 1.0}), (std::array<int, 3>{0, 0, 3}));
  EXPECT_EQ(g.coords({0.25, 0.0, 0.0})[0], 1);  // exactly on a cell boundary: the upper cell
}

}  // namespace
}  // namespace sable
