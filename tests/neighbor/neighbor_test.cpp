#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>
#include <vector>

#include "sable/core/random.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/verlet_list.hpp"

namespace sable {
namespace {

// A polydisperse random cloud (size ratio `ratio`), sorted into cell order.
struct Cloud {
  ParticleStore p;
  CellGrid grid;
  CellBinning bins;
};

Cloud make_cloud(std::size_t n, double r_min, double ratio, double box, double reach, std::uint64_t seed) {
  Cloud c;
  RandomStream rng(seed);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = r_min * (1.0 + (ratio - 1.0) * rng.uniform());
    c.p.add(static_cast<std::int64_t>(k), 0, r, 1000.0, {rng.uniform(0, box), rng.uniform(0, box), rng.uniform(0, box)});
  }
  const double cell = 2.0 * r_min * ratio + reach;
  c.grid = CellGrid({0, 0, 0}, {box, box, box}, cell);
  c.p.permute(cell_order(c.grid, c.p, n));
  c.bins = bin_sorted(c.grid, c.p, n);
  return c;
}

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
    const PairList list = build_pair_list(c.grid, c.bins, c.p, c.p.size(), reach, 0);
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

TEST(CellColoring, FootprintsOfSameColorCellsAreDisjointOnEveryGrid) {
  // Brute force on small grids of every shape: a cell writes itself and its half-stencil cells.
  for (int nx = 1; nx <= 7; ++nx)
    for (int ny = 1; ny <= 7; ny += 2)
      for (int nz = 1; nz <= 5; ++nz) {
        const CellGrid g({0, 0, 0}, {nx * 1.0, ny * 1.0, nz * 1.0}, 1.0);
        std::vector<std::vector<int>> owner(kColors, std::vector<int>(g.cells(), -1));
        for (int c = 0; c < static_cast<int>(g.cells()); ++c) {
          const auto cc = g.coords_of(c);
          const int color = cell_color(cc);
          auto claim = [&](int x, int y, int z) {
            if (!g.contains(x, y, z)) return;
            int& o = owner[static_cast<std::size_t>(color)][static_cast<std::size_t>(g.index(x, y, z))];
            EXPECT_TRUE(o == -1 || o == c) << "cells " << o << " and " << c << " of color " << color << " both write "
                                           << g.index(x, y, z);
            o = c;
          };
          claim(cc[0], cc[1], cc[2]);
          for (const auto& s : kHalfStencil) claim(cc[0] + s[0], cc[1] + s[1], cc[2] + s[2]);
        }
      }
}

TEST(CellColoring, ParityColoringWouldConflict) {
  // The trap of parallel-notes.md: (0,0,0) and (2,0,0) share a parity class and both write (1,1,0).
  EXPECT_NE(cell_color({0, 0, 0}), cell_color({2, 0, 0}));
  EXPECT_EQ(cell_color({0, 0, 0}), cell_color({3, 0, 0}));
}

TEST(CellColoring, NoParticleIsWrittenByTwoCellsOfOneColorThroughTheActualLists) {
  const double reach = 3e-4;
  const Cloud c = make_cloud(4000, 5e-4, 4.0, 0.03, reach, 7);
  const PairList list = build_pair_list(c.grid, c.bins, c.p, c.p.size(), reach, 0);
  for (int color = 0; color < kColors; ++color) {
    std::vector<int> writer(c.p.size(), -1);
    for (const int cell : c.bins.cells_of_color[static_cast<std::size_t>(color)])
      for (std::uint32_t i = c.bins.begin(cell); i < c.bins.end(cell); ++i) {
        auto write = [&](std::uint32_t q) {
          EXPECT_TRUE(writer[q] == -1 || writer[q] == cell) << "particle " << q << " written by cells " << writer[q]
                                                            << " and " << cell;
          writer[q] = cell;
        };
        write(i);
        for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) write(list.partner[k]);
      }
  }
}

TEST(CellBinning, ParticlesAreSortedByCellThenId) {
  const Cloud c = make_cloud(2000, 5e-4, 2.0, 0.02, 1e-4, 11);
  for (std::size_t i = 1; i < c.p.size(); ++i) {
    const int a = c.grid.index(c.p.position[i - 1]), b = c.grid.index(c.p.position[i]);
    EXPECT_TRUE(a < b || (a == b && c.p.id[i - 1] < c.p.id[i]));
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
