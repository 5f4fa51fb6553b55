#include "sable/walls/wall.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sable/sim/measure.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

TEST(WallGeometry, PlaneGapIsSignedDistanceLessRadius) {
  const WallShape s = Plane{{0, 0, 1}, {0, 0, 1}};
  const auto c = wall_contact(s, {0, 0, 0.5}, {3, 4, 1.6}, 0.2);
  EXPECT_TRUE(c.active);
  EXPECT_NEAR(c.gap, -0.1, 1e-15);
  EXPECT_EQ(c.normal, (Vec3{0, 0, 1}));
}

TEST(WallGeometry, CylinderActsOnItsInnerSurfaceWithinItsAxialExtent) {
  const WallShape s = Cylinder{{0, 0, 0}, {0, 0, 1}, 0.03, 0.0, 0.05};
  const auto c = wall_contact(s, {}, {0.0285, 0, 0.01}, 0.0015);
  EXPECT_TRUE(c.active);
  EXPECT_NEAR(c.gap, 0.0, 1e-15);
  EXPECT_NEAR(c.normal.x, -1.0, 1e-15);  // points back to the axis
  EXPECT_GT(wall_contact(s, {}, {0.0285, 0, 0.06}, 0.0015).gap, 0.0);    // above the ring: apart
  const auto moved = wall_contact(s, {0.0, 0.0, 0.02}, {0.0285, 0, 0.06}, 0.0015);  // ring moved up
  EXPECT_TRUE(moved.active);
  EXPECT_NEAR(moved.gap, 0.0, 1e-15);
}

// The split of a shear box: a grain that has slid under the upper ring touches its lower end face,
// which pushes it down, and a grain at the rim touches the edge along the line to the rim.
TEST(WallGeometry, RingEndFaceAndEdgePushAlongTheShortestLine) {
  const WallShape ring = Cylinder{{0, 0, 0}, {0, 0, 1}, 0.03, 0.015, 0.04, 0.01};
  const auto face = wall_contact(ring, {}, {0.032, 0, 0.0141}, 0.0015);  // under the face, 0.9 mm in
  EXPECT_TRUE(face.active);
  EXPECT_NEAR(face.gap, 0.0009 - 0.0015, 1e-15);
  EXPECT_NEAR(face.normal.z, -1.0, 1e-15);
  const auto edge = wall_contact(ring, {}, {0.029, 0, 0.014}, 0.0015);  // below and inside the rim
  EXPECT_NEAR(edge.gap, std::sqrt(2.0) * 0.001 - 0.0015, 1e-15);
  EXPECT_NEAR(edge.normal.x, -std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(edge.normal.z, -std::sqrt(0.5), 1e-15);
  const auto outside = wall_contact(ring, {}, {0.0415, 0, 0.02}, 0.0015);  // beyond the outer surface
  EXPECT_NEAR(outside.gap, 0.0, 1e-15);
  EXPECT_NEAR(outside.normal.x, 1.0, 1e-15);
}

TEST(WallGeometry, CentreInsideTheRingMaterialLeavesByTheNearestFace) {
  const WallShape ring = Cylinder{{0, 0, 0}, {0, 0, 1}, 0.03, 0.0, 0.04, 0.01};
  const auto c = wall_contact(ring, {}, {0.0305, 0, 0.02}, 0.0015);
  EXPECT_NEAR(c.gap, -0.0005 - 0.0015, 1e-15);
  EXPECT_NEAR(c.normal.x, -1.0, 1e-15);
  EXPECT_FALSE(wall_contact(ring, {}, {0, 0, 0.05}, 0.0015).active);  // on the axis beyond the ends: far
}

TEST(WallGeometry, VelocityProfileInterpolatesBetweenKnots) {
  const VelocityProfile v{{0.0, 1.0, 2.0}, {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}}};
  EXPECT_EQ(v.at(-1.0), (Vec3{0, 0, 0}));
  EXPECT_EQ(v.at(0.5), (Vec3{0.5, 0, 0}));
  EXPECT_EQ(v.at(1.5), (Vec3{1, 1, 0}));
  EXPECT_EQ(v.at(5.0), (Vec3{1, 2, 0}));
}

TEST(WallMotion, PrescribedVelocityMovesTheWallAndItsWorkIsForceTimesDistance) {
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", "none", "none");
  b.all_pairs([](PairProperties& p) { p.restitution = 1.0; });  // no dashpot: all work goes into the grain
  b.grain(0, 1.5e-3, {0, 0, 0.01}).wall("piston", Plane{{0, 0, 0}, {0, 0, 1}}, 1);
  System sys = b.build();
  std::get<Plane>(sys.walls[0].shape).point = {0, 0, 0.0085 - 1e-6};
  sys.walls[0].motion = VelocityProfile::constant({0, 0, 0.01});
  sys.dt = 1e-7;  // ~190 steps per contact: the force switch-on error (first order in dt) is small
  Simulation sim(std::move(sys), 2e-4);
  sim.setup();
  for (int s = 0; s < 50000; ++s) sim.step();
  const Wall& w = sim.system().walls[0];
  EXPECT_NEAR(w.displacement.z, 5e-5, 1e-15);
  EXPECT_GT(w.work, 0.0);  // pushing the grain up
  const auto m = measure(sim.system(), sim.neighbors());
  EXPECT_NEAR(m.energy.work_walls, m.energy.kinetic() + m.energy.elastic, 1e-4 * w.work);
}

TEST(WallMotion, LoadControlledLidCarriesItsLoadAtRest) {
  // A lid pressing a single grain on a floor with F = 2 N settles where the contact force is 2 N.
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", "none", "none");
  b.all_pairs([](PairProperties& p) {
    p.restitution = 0.3;
    p.normal_stiffness = 1e6;
  });
  const double r = 1.5e-3;
  b.grain(0, r, {0, 0, r}).wall("floor", Plane{{0, 0, 0}, {0, 0, 1}}, 1).wall("lid", Plane{{0, 0, 2 * r}, {0, 0, -1}}, 1);
  System sys = b.build();
  sys.walls[1].motion = LoadControl{{0, 0, -1}, 2.0, 1e-3, 2.0};
  Simulation sim(std::move(sys), 2e-4);
  sim.setup();
  for (int s = 0; s < 200000; ++s) sim.step();
  const auto& w = sim.system().walls;
  EXPECT_NEAR(w[1].force.z, 2.0, 1e-6);      // grains push the lid up with the load
  EXPECT_NEAR(w[0].force.z, -2.0, 1e-6);     // and the floor down
  // Two contacts in series, each compressed by F/K_n.
  EXPECT_NEAR(w[1].displacement.z, -2 * 2.0 / 1e6, 1e-9);
}

}  // namespace
}  // namespace sable
