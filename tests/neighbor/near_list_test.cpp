#include <gtest/gtest.h>

#include <vector>

#include "sable/neighbor/near_list.hpp"

namespace sable {
namespace {

// Grain 0 (R = 1 mm) at the origin and grains 1–5 along x at gaps −10, 0, 4.9, 5.1 and 40 µm
// from it (centres 2 mm + gap away), all listed in grain 0's row; grain 2's row lists grain 3,
// which overlaps it (their centres 4.9 µm apart): below any margin.
struct Row {
  ParticleStore p;
  PairList list;
};

Row make_row() {
  Row r;
  const double R = 1e-3;
  const std::vector<double> gaps{-10e-6, 0.0, 4.9e-6, 5.1e-6, 40e-6};
  r.p.add(0, 0, R, 2500.0, {0, 0, 0});
  for (std::size_t k = 0; k < gaps.size(); ++k)
    r.p.add(static_cast<std::int64_t>(k + 1), 0, R, 2500.0, {2 * R + gaps[k], 0, 0});
  r.list.row_start = {0, 5, 5, 6, 6, 6, 6};
  r.list.partner = {1, 2, 3, 4, 5, 3};
  r.list.width = 3;
  r.list.history.assign(r.list.partner.size() * 3, 0.0);
  return r;
}

TEST(NearList, KeepsTheEntriesWhoseGapIsBelowTheMarginInTheListsOrder) {
  const Row r = make_row();
  const NearList near = filter_near(r.list, r.p, 5e-6);
  // Row 0: the overlapping pair, the one just touching, the one 4.9 µm apart; not 5.1 nor 40 µm.
  EXPECT_EQ(near.row_start, (std::vector<std::uint32_t>{0, 3, 3, 4, 4, 4, 4}));
  // Each near entry names its Verlet entry: the partner and the pair's history.
  EXPECT_EQ(near.entry, (std::vector<std::uint32_t>{0, 1, 2, 5}));
}

TEST(NearList, AWiderMarginKeepsTheWiderGapsAndAZeroMarginOnlyTheOverlaps) {
  const Row r = make_row();
  EXPECT_EQ(filter_near(r.list, r.p, 50e-6).entry, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(filter_near(r.list, r.p, 0.0).entry, (std::vector<std::uint32_t>{0, 5}));
}

TEST(NearPairs, StandsInOnlyAfterAFilterAndWhileTheGrainsHaveMovedLessThanHalfItsMargin) {
  const Row r = make_row();
  NearPairs near(5e-6, 50e-6);
  near.moved(1e-9);
  EXPECT_FALSE(near.usable()) << "no filter yet";
  near.filter(r.list, r.p);  // at 1 nm a step the margin would last 2500 steps: it is the least
  EXPECT_DOUBLE_EQ(near.margin(), 5e-6);
  near.evaluated(false);
  EXPECT_FALSE(near.usable()) << "nobody said how far the grains moved";
  near.moved(2.4e-6);
  EXPECT_TRUE(near.usable());
  near.evaluated(true);
  near.moved(0.2e-6);  // 2.6 µm in all: two grains may have closed 5.2 µm
  EXPECT_FALSE(near.usable());
  near.invalidate();
  near.moved(0.0);
  EXPECT_FALSE(near.usable()) << "after a rebuild";
  EXPECT_EQ(near.filters(), 1);
  EXPECT_EQ(near.near_evaluations(), 1);
}

TEST(NearPairs, TheMarginLastsThirtyTwoStepsAtTheLastStepsSpeedWithinItsBounds) {
  const Row r = make_row();
  NearPairs near(5e-6, 50e-6);
  near.moved(0.5e-6);  // fast grains: 32 such steps close 2 × 16 µm
  near.filter(r.list, r.p);
  EXPECT_DOUBLE_EQ(near.margin(), 32e-6);
  near.moved(10e-6);  // faster still: the margin stops at its upper bound
  near.filter(r.list, r.p);
  EXPECT_DOUBLE_EQ(near.margin(), 50e-6);
  EXPECT_FALSE(NearPairs().enabled());
}

}  // namespace
}  // namespace sable
