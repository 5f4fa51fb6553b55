// Each phase's least, mean and most time over the ranks (io/phase_spread.hpp), as every rank gets
// them from the one collective call. Here, with the MPI tests: it needs ranks to spread over.
#include <gtest/gtest.h>

#include "sable/io/phase_spread.hpp"

namespace sable {
namespace {

TEST(PhaseSpread, EveryRankGetsTheLeastMeanAndMostOfEachPhaseOverTheRanks) {
  const Comm world = Comm::world();
  const int r = world.rank(), n = world.size();
  PhaseTimer mine;
  mine.set_seconds(Phase::contact_forces, 1.0 + r);  // ranks 1, 2, …, n seconds
  mine.set_seconds(Phase::exchange, r == 0 ? 0.5 : 0.25);
  const PhaseSpread s = phase_spread(world, mine);
  EXPECT_EQ(s.ranks, n);
  EXPECT_DOUBLE_EQ(s.least.seconds(Phase::contact_forces), 1.0);
  EXPECT_DOUBLE_EQ(s.most.seconds(Phase::contact_forces), static_cast<double>(n));
  EXPECT_DOUBLE_EQ(s.mean.seconds(Phase::contact_forces), 0.5 * (n + 1));
  EXPECT_DOUBLE_EQ(s.least.seconds(Phase::exchange), n == 1 ? 0.5 : 0.25);
  EXPECT_DOUBLE_EQ(s.most.seconds(Phase::exchange), 0.5);
  EXPECT_DOUBLE_EQ(s.mean.seconds(Phase::exchange), (0.5 + 0.25 * (n - 1)) / n);
  EXPECT_EQ(s.most.seconds(Phase::integrate), 0.0);
}

}  // namespace
}  // namespace sable
