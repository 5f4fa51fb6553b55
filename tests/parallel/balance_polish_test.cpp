// The polish after METIS: overloaded parts hand boundary blocks to lighter neighbours until each
// is within a block of its share, the cut does not grow where a plane can carry the balance, blocks
// without work stay, and a map that no move improves comes back as it went in. Serial.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "sable/parallel/balance_polish.hpp"
#include "sable/parallel/decomposition.hpp"

namespace sable {
namespace {

std::size_t index(const std::array<int, 3>& d, int x, int y, int z) {
  return static_cast<std::size_t>(x + d[0] * (y + d[1] * z));
}

// Each part's work over its share of the total.
std::vector<double> relative_loads(const std::vector<int>& part, const std::vector<std::int64_t>& work,
                                   const std::vector<double>& shares) {
  std::vector<double> load(shares.size(), 0.0);
  double total = 0.0;
  for (std::size_t b = 0; b < part.size(); ++b) {
    load[static_cast<std::size_t>(part[b])] += static_cast<double>(work[b]);
    total += static_cast<double>(work[b]);
  }
  for (std::size_t r = 0; r < load.size(); ++r) load[r] /= shares[r] * total;
  return load;
}

// Block faces between different parts: what the ghosts grow with.
int cut_faces(const std::array<int, 3>& d, const std::vector<int>& part) {
  int cut = 0;
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x) {
        const int p = part[index(d, x, y, z)];
        if (x + 1 < d[0] && part[index(d, x + 1, y, z)] != p) ++cut;
        if (y + 1 < d[1] && part[index(d, x, y + 1, z)] != p) ++cut;
        if (z + 1 < d[2] && part[index(d, x, y, z + 1)] != p) ++cut;
      }
  return cut;
}

// Two parts split by the plane x = split: part 0 below it.
std::vector<int> plane_split(const std::array<int, 3>& d, int split) {
  std::vector<int> part(static_cast<std::size_t>(d[0] * d[1] * d[2]));
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x) part[index(d, x, y, z)] = x < split ? 0 : 1;
  return part;
}

// Uniform work on the blocks `d`, two halves split by the plane x = split, polished: the maps
// before and after, and each half's load before and after, relative to its share.
struct PolishedSplit {
  std::vector<int> before, after;
  std::vector<double> load_before, load;
};
PolishedSplit polish_plane_split(const std::array<int, 3>& d, int split, std::int64_t unit) {
  const std::vector<std::int64_t> work(static_cast<std::size_t>(d[0] * d[1] * d[2]), unit);
  const std::vector<double> halves{0.5, 0.5};
  PolishedSplit out;
  out.before = plane_split(d, split);
  out.load_before = relative_loads(out.before, work, halves);
  out.after = polish_balance(d, work, halves, out.before);
  out.load = relative_loads(out.after, work, halves);
  return out;
}

TEST(BalancePolish, AnOverloadedHalfHandsALayerAcrossAndTheCutStaysAPlane) {
  // Uniform work, the plane one layer off the middle: part 0 holds 9/16 of the work (1.125 × its
  // share). Balance needs one layer of blocks moved; moved as a layer, the cut is a plane again.
  const std::array<int, 3> d{16, 8, 6};
  const PolishedSplit s = polish_plane_split(d, 9, 7);
  ASSERT_NEAR(s.load_before[0], 1.125, 1e-12);
  EXPECT_LE(*std::max_element(s.load.begin(), s.load.end()), 1.0 + kPolishTolerance);
  EXPECT_LE(cut_faces(d, s.after), cut_faces(d, s.before));
  EXPECT_EQ(s.after, plane_split(d, 8)) << "the layer x = 8 goes over whole";
}

TEST(BalancePolish, AFinelyBlockedHalfHandsOverMoreBlocksThanAThousandRounds) {
  // 64 × 32 × 20 blocks, the plane two layers off the middle: 1280 blocks must move, one a round
  // (a cap of 1024 rounds stopped such a polish at 1.03). The cut ends a plane but for the last
  // layer's unfinished row (the tolerance stops it a few blocks short).
  const std::array<int, 3> d{64, 32, 20};
  const PolishedSplit s = polish_plane_split(d, 34, 3);
  ASSERT_NEAR(s.load_before[0], 1.0625, 1e-12);
  EXPECT_LE(*std::max_element(s.load.begin(), s.load.end()), 1.0 + kPolishTolerance);
  EXPECT_LE(cut_faces(d, s.after), cut_faces(d, s.before) + 2 * 32 + 2);
}

TEST(BalancePolish, EveryPartEndsWithinABlockOfItsShare) {
  // Uneven work (blocks of 1 to 9 units) and uneven shares, from a map far off them: each part
  // ends within one block's work of its share (the granularity), whatever the start.
  const std::array<int, 3> d{12, 10, 8};
  std::vector<std::int64_t> work(12 * 10 * 8);
  for (std::size_t b = 0; b < work.size(); ++b) work[b] = 1 + static_cast<std::int64_t>((b * 7919) % 9);
  const std::vector<double> shares{0.2, 0.3, 0.5};
  std::vector<int> start(work.size());
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x) start[index(d, x, y, z)] = x < 4 ? 0 : (x < 8 ? 1 : 2);  // a third each
  const double total = static_cast<double>(std::accumulate(work.begin(), work.end(), std::int64_t{0}));
  const auto before = relative_loads(start, work, shares);
  ASSERT_GT(*std::max_element(before.begin(), before.end()), 1.5);
  const std::vector<int> after = polish_balance(d, work, shares, start);
  const auto load = relative_loads(after, work, shares);
  for (std::size_t r = 0; r < shares.size(); ++r) {
    const double block = 9.0 / (shares[r] * total);  // the heaviest block, relative to part r
    EXPECT_LE(load[r], 1.0 + kPolishTolerance + block) << "part " << r;
  }
  EXPECT_EQ(polish_balance(d, work, shares, start), after) << "the same input, the same map";
}

TEST(BalancePolish, BlocksWithoutWorkStayWhereTheyAre) {
  // Grains in the lower half only; part 0 owns the left 10 of 16 columns over the whole height.
  // The polish balances the grains and moves no empty block above them.
  const std::array<int, 3> d{16, 4, 8};
  std::vector<std::int64_t> work(16 * 4 * 8, 0);
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 16; ++x) work[index(d, x, y, z)] = 5;
  const std::vector<double> halves{0.5, 0.5};
  const std::vector<int> before = plane_split(d, 10);
  const std::vector<int> after = polish_balance(d, work, halves, before);
  for (std::size_t b = 0; b < work.size(); ++b)
    if (work[b] == 0) {
      EXPECT_EQ(after[b], before[b]) << "empty block " << b;
    }
  const auto load = relative_loads(after, work, halves);
  EXPECT_LE(*std::max_element(load.begin(), load.end()), 1.0 + kPolishTolerance);
}

TEST(BalancePolish, AMapThatNoMoveImprovesComesBackUnchanged) {
  // Two blocks of 3 and 1 units: moving either one only makes the other part heavier than 3.
  const std::array<int, 3> d{2, 1, 1};
  const std::vector<std::int64_t> work{3, 1};
  const std::vector<int> start{0, 1};
  EXPECT_EQ(polish_balance(d, work, std::vector<double>{0.5, 0.5}, start), start);
  // One part: nothing to balance.
  EXPECT_EQ(polish_balance(d, work, std::vector<double>{1.0}, std::vector<int>{0, 0}), (std::vector<int>{0, 0}));
}

TEST(BalancePolish, PartitionsOfASettledLayerComeOutWithinTwoPerMilleOfEven) {
  // The weak beads case's grid on 2 ranks (36 × 18 × 24 cells of one cell a block, 7 layers of
  // grains): METIS alone left 1.010 on it (its tolerance is 1.03); partition_blocks now polishes.
  const CellGrid grid({-0.002, -0.002, -0.002}, {0.122, 0.062, 0.08}, 0.0034);
  for (const int ranks : {2, 3, 4}) {
    Decomposition dec(grid, ranks);
    std::vector<std::int64_t> work(dec.blocks(), 0);
    for (int z = 0; z < 7; ++z)
      for (int y = 0; y < grid.dims()[1]; ++y)
        for (int x = 0; x < grid.dims()[0]; ++x)
          work[static_cast<std::size_t>(dec.block_of_cell(grid.index(x, y, z)))] += 20 + (x * 31 + y * 17 + z * 7) % 11;
    dec.partition(work, Comm::self());
    EXPECT_LT(dec.imbalance(work), 1.002) << ranks << " ranks";
  }
}

}  // namespace
}  // namespace sable
