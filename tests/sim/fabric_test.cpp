#include "sable/sim/fabric.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/test_system.hpp"

namespace sable {
namespace {

Vec3 in_xz(double deg) {
  const double a = deg * std::numbers::pi / 180.0;
  return {std::cos(a), 0.0, std::sin(a)};
}

TEST(Fabric, VerticalChainsGiveAllWeightOnZAndInclinationNinety) {
  const Tensor3 F = fabric_of({{0, 0, 1}, {0, 0, -1}, {0, 0, 1}});
  EXPECT_DOUBLE_EQ(F[2][2], 1.0);
  EXPECT_DOUBLE_EQ(F[0][0], 0.0);
  EXPECT_DOUBLE_EQ(major_direction_inclination(F, {1, 0, 0}, {0, 0, 1}), 90.0);
  EXPECT_DOUBLE_EQ(in_plane_anisotropy(F, {1, 0, 0}, {0, 0, 1}), 1.0);
}

TEST(Fabric, IsotropicStarHasTraceOneAndEqualDiagonal) {
  const Tensor3 F = fabric_of({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}});
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(F[a][a], 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(F[0][2], 0.0, 1e-15);
  EXPECT_NEAR(in_plane_anisotropy(F, {1, 0, 0}, {0, 0, 1}), 0.0, 1e-15);
}

// Contacts along 40° (twice) and 130° (once) in the x–z plane: the closed form of the 2 × 2
// fabric gives F11 − F22 = (2 cos 80° + cos 260°)/3, 2 F12 = (2 sin 80° + sin 260°)/3, and the
// major direction at half the angle of that vector.
TEST(Fabric, MajorDirectionOfAnInclinedSetMatchesTheClosedForm) {
  const Tensor3 F = fabric_of({in_xz(40), in_xz(40), in_xz(130)});
  const double c = (2 * std::cos(80 * std::numbers::pi / 180) + std::cos(260 * std::numbers::pi / 180)) / 3;
  const double s = (2 * std::sin(80 * std::numbers::pi / 180) + std::sin(260 * std::numbers::pi / 180)) / 3;
  const double expected = 0.5 * std::atan2(s, c) * 180 / std::numbers::pi;
  EXPECT_NEAR(major_direction_inclination(F, {1, 0, 0}, {0, 0, 1}), expected, 1e-12);
  EXPECT_NEAR(expected, 40.0, 1e-9);  // a pair at right angles does not turn the major direction
  // Mirror image: contacts at 140° give 140°, not 40°: the sense of the shear is kept.
  EXPECT_NEAR(major_direction_inclination(fabric_of({in_xz(140), in_xz(140), in_xz(50)}), {1, 0, 0}, {0, 0, 1}),
              140.0, 1e-9);
}

// A fabric of contacts along three orthogonal directions turned about y by 30°, weighted 3 : 2 : 1:
// its principal values are the weights' shares (1/2, 1/3, 1/6) and its principal directions those
// three axes, whatever the turn.
TEST(Fabric, PrincipalAxesOfATurnedFabricAreItsWeightsAndItsAxes) {
  const double a = 30.0 * std::numbers::pi / 180.0;
  const Vec3 u{std::cos(a), 0.0, std::sin(a)}, v{0.0, 1.0, 0.0}, w{-std::sin(a), 0.0, std::cos(a)};
  const PrincipalAxes p = principal_axes(fabric_of({u, -1.0 * u, u, v, -1.0 * v, w}));
  EXPECT_NEAR(p.values[0], 0.5, 1e-14);
  EXPECT_NEAR(p.values[1], 1.0 / 3.0, 1e-14);
  EXPECT_NEAR(p.values[2], 1.0 / 6.0, 1e-14);
  EXPECT_NEAR(p.values[0] + p.values[1] + p.values[2], 1.0, 1e-14) << "the trace of a fabric";
  const Vec3 expected[3] = {u, v, w};  // each with its largest component positive
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p.directions[k][c], expected[k][c], 1e-12) << "axis " << k;
  // In the x–z plane the major direction is u's, 30°, as the in-plane closed form says.
  EXPECT_NEAR(major_direction_inclination(fabric_of({u, -1.0 * u, u, v, -1.0 * v, w}), {1, 0, 0}, {0, 0, 1}), 30.0, 1e-9);
}

// Three grains in a row along x, the middle one overlapping its neighbours by 1 µm and 3 µm:
// contact forces Kn δ = 1 N and 3 N; mean 2 N; strong network: the 3 N contact alone.
TEST(NetworkStats, MeanAndStrongNormalForceOfAHandBuiltChain) {
  test::SystemBuilder b({test::glass()}, "linear", "none", "none");
  b.all_pairs([](PairProperties& p) {
    p.normal_stiffness = 1e6;
    p.restitution = 1.0;
  });
  const double r = 1.5e-3;
  b.grain(0, r, {0, 0, 0}).grain(0, r, {2 * r - 1e-6, 0, 0}).grain(0, r, {4 * r - 4e-6, 0, 0});
  System sys = b.build();
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  const NetworkStats s = network_stats(sim.system(), sim.neighbors());
  EXPECT_EQ(s.contacts, 2);
  EXPECT_NEAR(s.mean_normal_force, 2.0, 1e-6);
  EXPECT_EQ(s.strong_contacts, 1);
  EXPECT_NEAR(s.strong_mean_normal_force, 3.0, 1e-6);
  EXPECT_NEAR(s.max_normal_force, 3.0, 1e-6);
  EXPECT_NEAR(s.fabric[0][0], 1.0, 1e-15);
  EXPECT_EQ(s.bridges, 0);
}

}  // namespace
}  // namespace sable
