// The verdict on the ranks' measured paces (sim/speed_balance.hpp): each rank's share of the work
// in proportion to its speed, a repartition only past the threshold and when the waiting it
// removes outweighs what the last one cost, nothing on a rank that measured nothing.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "sable/sim/speed_balance.hpp"

namespace sable {
namespace {

TEST(SpeedBalance, ARankTwiceAsSlowGetsAThirdOfTheWork) {
  // Equal work, rank 0 took twice the seconds: its speed is half the other's.
  const SpeedVerdict v = judge_speeds(std::vector<double>{2.0, 1.0}, std::vector<double>{500.0, 500.0}, 1.0, 1.05, 0.1);
  ASSERT_EQ(v.shares.size(), 2u);
  EXPECT_NEAR(v.shares[0], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(v.shares[1], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(v.imbalance, 2.0 / 1.5, 1e-12);
  EXPECT_NEAR(v.waited, 0.5, 1e-12);  // the slowest's 2 s against the mean 1.5 s
  EXPECT_TRUE(v.repartition);
}

TEST(SpeedBalance, SharesFollowWorkPerSecondNotSecondsAlone) {
  // Rank 1 did three times the work in the same seconds: three times as fast, already balanced
  // in time (no repartition), and a quarter / three quarters of the work if one came.
  const SpeedVerdict v = judge_speeds(std::vector<double>{1.0, 1.0}, std::vector<double>{100.0, 300.0}, 1.0, 1.05, 0.0);
  EXPECT_NEAR(v.shares[0], 0.25, 1e-12);
  EXPECT_NEAR(v.shares[1], 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(v.imbalance, 1.0);
  EXPECT_FALSE(v.repartition);
}

TEST(SpeedBalance, NoRepartitionBelowTheThresholdOrWhenItWouldCostMoreThanTheWait) {
  EXPECT_FALSE(judge_speeds(std::vector<double>{1.04, 1.0, 1.0}, std::vector<double>{1.0, 1.0, 1.0}, 1.0, 1.05, 0.0).repartition);
  EXPECT_TRUE(judge_speeds(std::vector<double>{1.2, 1.0, 1.0}, std::vector<double>{1.0, 1.0, 1.0}, 1.0, 1.05, 0.0).repartition);
  // The ranks waited 0.5 s for the slowest; the last repartition took 0.6 s.
  EXPECT_FALSE(judge_speeds(std::vector<double>{2.0, 1.0}, std::vector<double>{1.0, 1.0}, 1.0, 1.05, 0.6).repartition);
  // Paces a step over a window of 500 steps: 50 µs a step waited, 25 ms in all, against a
  // repartition of 20 ms or of 30 ms.
  const std::vector<double> pace{200e-6, 100e-6}, work{1.0, 1.0};
  EXPECT_NEAR(judge_speeds(pace, work, 500.0, 1.05, 0.02).waited, 0.025, 1e-15);
  EXPECT_TRUE(judge_speeds(pace, work, 500.0, 1.05, 0.02).repartition);
  EXPECT_FALSE(judge_speeds(pace, work, 500.0, 1.05, 0.03).repartition);
}

TEST(SpeedBalance, ANoisyWindowCannotStarveARank) {
  // Rank 0 measured ten times slower: counted at half the mean speed, not a tenth.
  const SpeedVerdict v = judge_speeds(std::vector<double>{10.0, 1.0}, std::vector<double>{1.0, 1.0}, 1.0, 1.05, 0.0);
  const double mean_speed = 0.5 * (0.1 + 1.0);
  EXPECT_NEAR(v.shares[0], 0.5 * mean_speed / (0.5 * mean_speed + 1.0), 1e-12);
  EXPECT_GT(v.shares[0], 0.2);
}

TEST(SpeedBalance, NothingMovesWhenARankMeasuredNothingOrOneRankRuns) {
  const SpeedVerdict idle = judge_speeds(std::vector<double>{0.0, 1.0}, std::vector<double>{1.0, 1.0}, 1.0, 1.05, 0.0);
  EXPECT_FALSE(idle.repartition);
  EXPECT_TRUE(idle.shares.empty());
  const SpeedVerdict empty_rank = judge_speeds(std::vector<double>{1.0, 3.0}, std::vector<double>{0.0, 1.0}, 1.0, 1.05, 0.0);
  EXPECT_FALSE(empty_rank.repartition);
  EXPECT_FALSE(judge_speeds(std::vector<double>{1.0}, std::vector<double>{1.0}, 1.0, 1.05, 0.0).repartition);
  EXPECT_THROW(judge_speeds(std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}, 1.0, 1.05, 0.0), std::logic_error);
}

}  // namespace
}  // namespace sable
