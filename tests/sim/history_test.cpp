// Contact history belongs to the pair, not to a list entry: it survives neighbor rebuilds and the
// reordering of grains, and bridges form at contact and break at the rupture distance in a run.
#include <gtest/gtest.h>

#include <cmath>

#include "sable/laws/cohesion_capillary.hpp"
#include "sable/sim/measure.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

TEST(ContactHistory, TangentialSpringSurvivesARebuildUnchanged) {
  test::SystemBuilder b({test::glass()}, "hertz", "spring", "none");
  const double r = 1.5e-3;
  b.grain(0, r, {0, 0, 0}, {0, 0, 0}).grain(0, r, {2 * r - 1e-6, 0, 0}, {0, 0.01, 0});
  System sys = b.build();
  sys.dt = 1e-8;
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  for (int s = 0; s < 50; ++s) sim.step();
  const auto before = sim.neighbors().pairs().history;
  ASSERT_EQ(before.size(), 3u);
  ASSERT_NE(before[1], 0.0);
  const auto rebuilds = sim.neighbors().rebuild_count();
  sim.neighbors().rebuild(sim.system());
  EXPECT_EQ(sim.neighbors().rebuild_count(), rebuilds + 1);
  EXPECT_EQ(sim.neighbors().pairs().history, before);
}

TEST(ContactHistory, BridgeFormsAtContactAndBreaksBeyondRuptureDistanceInARun) {
  test::SystemBuilder b({test::glass()}, "linear", "none", "capillary");
  b.all_pairs([](PairProperties& p) {
    p.bridge_volume = 2.8e-10;
    p.restitution = 0.9;
  });
  const double r = 1.5e-3, v = 0.25;
  b.grain(0, r, {-r - 1e-6, 0, 0}, {v, 0, 0}).grain(0, r, {r + 1e-6, 0, 0}, {-v, 0, 0});
  System sys = b.build();
  sys.dt = 1e-7;
  Simulation sim(std::move(sys), 1e-3);
  sim.setup();
  const double d_rupt = CapillaryBridge::rupture_distance(2.8e-10, 0.0);
  bool formed = false, broke = false;
  double max_gap_with_bridge = 0.0;
  for (int s = 0; s < 400000 && !broke; ++s) {
    sim.step();
    const auto& p = sim.system().particles;
    const double gap = norm(p.position[0] - p.position[1]) - 2 * r;
    const double volume = sim.neighbors().pairs().entries() ? sim.neighbors().pairs().history[0] : 0.0;
    if (volume > 0.0) {
      formed = true;
      max_gap_with_bridge = std::max(max_gap_with_bridge, gap);
    } else if (formed) {
      broke = true;
      EXPECT_GT(gap, d_rupt);
    }
    if (!formed) {
      EXPECT_LT(gap, 1e-5) << "a bridge must not form before contact";
    }
  }
  // Rebounding at 2ve = 0.45 m/s the grains carry ~1.8e-6 J, more than the ~3e-7 J the bridge can take.
  EXPECT_TRUE(formed);
  EXPECT_TRUE(broke);
  EXPECT_LE(max_gap_with_bridge, d_rupt);
}

}  // namespace
}  // namespace sable
