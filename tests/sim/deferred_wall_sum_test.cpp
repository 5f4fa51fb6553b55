// The walls' resultants held for the next step's verdict (sim/deferred_wall_sum.hpp): only a
// scene without load control may hold them, and the held step's second half of the walls' work is
// −F · v dt / 2 with the velocity the wall had in that step, not the one it has when the sum lands.
#include <gtest/gtest.h>

#include <stdexcept>

#include "sable/sim/deferred_wall_sum.hpp"
#include "sable/sim/integrator.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

System box() {
  test::SystemBuilder b({test::glass()}, "hertz", "spring", "none");
  b.grain(0, 1e-3, {5e-3, 5e-3, 5e-3});
  b.cube_walls(0.01, 0);
  return b.build();
}

WallResultants pushes(std::size_t walls, double f) {
  WallResultants r{std::vector<ExactSum3>(walls), std::vector<ExactSum3>(walls)};
  for (std::size_t w = 0; w < walls; ++w) {
    r.force[w].add(Vec3{f * static_cast<double>(w + 1), -2.0 * f, 0.5 * f});
    r.torque[w].add(Vec3{0.0, 1e-3 * f, 0.0});
  }
  return r;
}

TEST(DeferredWallSum, OnlyAScenesWithoutLoadControlMayWaitForTheirWallsResultants) {
  System sys = box();
  EXPECT_TRUE(DeferredWallSum::allowed(sys));
  sys.walls.back().motion = LoadControl{{0, 0, -1}, 1.0, 1e-3, 0.0};
  EXPECT_FALSE(DeferredWallSum::allowed(sys));
}

TEST(DeferredWallSum, TheHeldStepsWorkUsesTheVelocityTheWallHadInThatStep) {
  System sys = box();
  const double dt = 1e-6;
  const std::size_t nw = sys.walls.size();
  sys.walls[0].velocity = {0.02, 0.0, 0.0};
  sys.walls[1].velocity = {0.0, -0.01, 0.03};
  DeferredWallSum held;
  EXPECT_TRUE(held.sums().empty());
  held.hold(sys, pushes(nw, 3.0));
  EXPECT_TRUE(held.pending());
  EXPECT_EQ(held.sums().size(), 2 * nw);
  EXPECT_THROW(held.hold(sys, pushes(nw, 1.0)), std::logic_error);  // one step at a time
  const Vec3 v0 = sys.walls[0].velocity, v1 = sys.walls[1].velocity;
  sys.walls[0].velocity = {-5.0, 0.0, 0.0};  // the next step's drift has moved on
  sys.walls[1].velocity = {};
  held.settle(sys, dt);  // one rank: the sums are the totals
  EXPECT_FALSE(held.pending());
  EXPECT_EQ(sys.walls[0].force, (Vec3{3.0, -6.0, 1.5}));
  EXPECT_EQ(sys.walls[1].force, (Vec3{6.0, -6.0, 1.5}));
  EXPECT_EQ(sys.walls[1].torque, (Vec3{0.0, 3e-3, 0.0}));
  EXPECT_DOUBLE_EQ(sys.walls[0].work, -half_step_work(sys.walls[0].force, v0, dt));
  EXPECT_DOUBLE_EQ(sys.walls[1].work, -half_step_work(sys.walls[1].force, v1, dt));
  EXPECT_DOUBLE_EQ(sys.walls[0].work, -0.5 * 3.0 * 0.02 * dt);
  EXPECT_EQ(sys.walls[2].work, 0.0);  // at rest
  held.settle(sys, dt);  // nothing held: nothing more
  EXPECT_DOUBLE_EQ(sys.walls[0].work, -0.5 * 3.0 * 0.02 * dt);
}

TEST(DeferredWallSum, ResultantsForTheWrongNumberOfWallsAreRefused) {
  System sys = box();
  DeferredWallSum held;
  EXPECT_THROW(held.hold(sys, pushes(sys.walls.size() - 1, 1.0)), std::logic_error);
  EXPECT_FALSE(held.pending());
}

}  // namespace
}  // namespace sable
