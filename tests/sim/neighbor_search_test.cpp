// The traversal blocks a grid and a grains' box get (sim/neighbor_search.cpp): never below the
// race-free edge, longer where the grains leave every color enough blocks for the threads, and
// one block across an axis the box is thin along.
#include <gtest/gtest.h>

#include <array>

#include "sable/sim/neighbor_search.hpp"

namespace sable {
namespace {

// Blocks of each color inside the box [lo, hi] of cells, counted one by one.
std::array<long, kColors> blocks_per_color(const CellGrid& g, const std::array<int, 3>& e, const std::array<int, 3>& lo,
                                           const std::array<int, 3>& hi) {
  std::array<long, kColors> n{};
  for (int bz = lo[2] / e[2]; bz <= hi[2] / e[2]; ++bz)
    for (int by = lo[1] / e[1]; by <= hi[1] / e[1]; ++by)
      for (int bx = lo[0] / e[0]; bx <= hi[0] / e[0]; ++bx) ++n[static_cast<std::size_t>(g.block_color(g.index(bx * e[0], by * e[1], bz * e[2])))];
  return n;
}

CellGrid grid_of(int nx, int ny, int nz, const std::array<int, 3>& edges = {2, 2, 2}) {
  CellGrid g({0, 0, 0}, {nx * 1.0, ny * 1.0, nz * 1.0}, 1.0);
  g.set_block_edges(edges);
  return g;
}

SearchRange one_size() { return SearchRange::for_sizes(0.25, 0.25, 0.5); }  // cells of 1, write span 1

// Every color with blocks in the box has at least 16; returns how many colors have none.
int expect_colors_shareable(const std::array<int, 3>& dims, const std::array<int, 3>& e, const std::array<int, 3>& lo,
                            const std::array<int, 3>& hi) {
  const auto n = blocks_per_color(grid_of(dims[0], dims[1], dims[2], e), e, lo, hi);
  int empty = 0;
  for (const long k : n) {
    if (k == 0) {
      ++empty;
    } else {
      EXPECT_GE(k, 16);
    }
  }
  return empty;
}

TEST(TraversalBlocks, TheStudysLayerIsOneBlockHighAndHalfTheColorsEmpty) {
  // The 3600 beads of bench/peers.py: 18 × 18 × 24 cells, grains in z cells 1–8. Longer blocks
  // along x or y would leave a color fewer than 16 blocks for the threads; one block across the
  // height leaves the four odd-z colors without any.
  const std::array<int, 3> dims{18, 18, 24}, lo{0, 0, 1}, hi{17, 17, 8};
  const auto e = traversal_block_edges(grid_of(18, 18, 24), one_size(), lo, hi);
  EXPECT_EQ(e, (std::array<int, 3>{2, 2, 16}));
  EXPECT_EQ(expect_colors_shareable(dims, e, lo, hi), 4);
}

TEST(TraversalBlocks, AWideFlatPackingGetsLongBlocks) {
  // 108 000 beads (89 × 107 × 24 cells, grains in z 1–8): 8 cells along x and y, one block across
  // the height (16 cells: the box's whole extent may take twice the longest edge).
  const std::array<int, 3> dims{89, 107, 24}, lo{1, 1, 1}, hi{87, 105, 8};
  const auto e = traversal_block_edges(grid_of(89, 107, 24), one_size(), lo, hi);
  EXPECT_EQ(e, (std::array<int, 3>{8, 8, 16}));
  EXPECT_EQ(expect_colors_shareable(dims, e, lo, hi), 4);
}

TEST(TraversalBlocks, ATallBoxKeepsEveryColor) {
  // Grains filling 60 cells in z: no axis is one block, all eight colors keep blocks.
  const std::array<int, 3> dims{40, 40, 60}, lo{0, 0, 0}, hi{39, 39, 59};
  const auto e = traversal_block_edges(grid_of(40, 40, 60), one_size(), lo, hi);
  for (const int edge : e) EXPECT_LE(edge, 8);
  EXPECT_EQ(expect_colors_shareable(dims, e, lo, hi), 0);
}

TEST(TraversalBlocks, EdgesStayAtLeastTwiceTheWriteSpanAndAtMostEight) {
  // A size ratio of 10 writes 5 cells away (neighbor_test's SearchRange case): edges of 10, never
  // shortened and never doubled past them, even on a huge grid.
  const SearchRange wide = SearchRange::for_sizes(1e-4, 1e-3, 0.0);
  ASSERT_EQ(wide.write_span(), 5);
  CellGrid g({0, 0, 0}, {0.4, 0.4, 0.4}, wide.min_cell());
  const auto d = g.dims();
  EXPECT_EQ(traversal_block_edges(g, wide, {0, 0, 0}, {d[0] - 1, d[1] - 1, d[2] - 1}), (std::array<int, 3>{10, 10, 10}));
  const CellGrid huge = grid_of(1000, 1000, 1000);
  EXPECT_EQ(traversal_block_edges(huge, one_size(), {0, 0, 0}, {999, 999, 999}), (std::array<int, 3>{8, 8, 8}));
}

TEST(TraversalBlocks, AFewGrainsKeepTheLeastEdge) {
  const CellGrid g = grid_of(100, 100, 100);
  EXPECT_EQ(traversal_block_edges(g, one_size(), {40, 40, 40}, {45, 45, 45}), (std::array<int, 3>{2, 2, 2}));
}

}  // namespace
}  // namespace sable
