#include "sable/shear/split_box.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sable/sim/simulation.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

constexpr double kR = 0.03, kr = 1.5e-3;

System box_with(const std::vector<Vec3>& grains, double lid_z, SplitBox& box) {
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", "none", "none");
  b.all_pairs([](PairProperties& p) {
    p.normal_stiffness = 1e6;
    p.restitution = 1.0;
  });
  for (const auto& x : grains) b.grain(0, kr, x);
  System sys = b.build();
  SplitBoxSpec spec;
  spec.material = 1;
  box = add_split_box(sys, spec, lid_z);
  sys.domain_lo = {-0.05, -0.05, -0.02};
  sys.domain_hi = {0.05, 0.05, 0.13};
  return sys;
}

TEST(SplitBox, OverlapAreaOfTwoDiscsMatchesTheClosedForm) {
  EXPECT_NEAR(overlap_area(kR, 0.0), std::numbers::pi * kR * kR, 1e-18);
  EXPECT_NEAR(overlap_area(kR, kR), (2.0 * std::numbers::pi / 3.0 - std::sqrt(3.0) / 2.0) * kR * kR, 1e-18);
  EXPECT_NEAR(overlap_area(kR, 2.0 * kR), 0.0, 1e-18);
  // 6 mm of shear in the 60 mm box leaves 87.29 % of the section: 2 acos(0.1) − 0.2 √3.96, over π.
  EXPECT_NEAR(overlap_area(kR, 6e-3) / (std::numbers::pi * kR * kR), 0.872889, 1e-6);
}

// A grain pressed 2 µm into the upper ring at +x and one 1 µm under the lid: T is the ring's x
// force, Kn δ = 2 N; the lid carries 1 N; the lower half sees nothing.
TEST(SplitBox, ShearForceIsTheUpperHalfsXForceAndTheLidCarriesItsContacts) {
  SplitBox box;
  System sys = box_with({{kR - kr + 2e-6, 0, 0.02}, {0, 0, 0.03 - kr + 1e-6}}, 0.03, box);
  place_split(sys, box, 0.015);
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  const BoxReadings r = read_box(sim.system(), box);
  EXPECT_NEAR(r.shear_force_upper, 2.0, 1e-9);
  EXPECT_NEAR(r.shear_force_lower, 0.0, 1e-12);
  EXPECT_NEAR(r.lid_force, 1.0, 1e-9);
  EXPECT_NEAR(r.height, 0.03, 1e-15);
}

// The same grain at the same place but below the split belongs to the lower half: the shear
// forces of the halves are read from their own walls.
TEST(SplitBox, AGrainBelowTheSplitPushesTheLowerHalf) {
  SplitBox box;
  System sys = box_with({{kR - kr + 2e-6, 0, 0.005}}, 0.05, box);
  place_split(sys, box, 0.015);
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  const BoxReadings r = read_box(sim.system(), box);
  EXPECT_NEAR(r.shear_force_upper, 0.0, 1e-12);
  EXPECT_NEAR(r.shear_force_lower, -2.0, 1e-9);
}

TEST(SplitBox, HeightAndSolidFractionFollowTheLidAndThePlate) {
  SplitBox box;
  System sys = box_with({{0, 0, 0.005}, {0.01, 0, 0.005}}, 0.02, box);
  sys.walls[box.lid].displacement = {0, 0, -0.005};
  sys.walls[box.bottom].displacement = {0.004, 0, 0.001};  // the plate moves with the lower half
  const BoxReadings r = read_box(sys, box);
  EXPECT_NEAR(r.height, 0.014, 1e-15);
  EXPECT_NEAR(r.shear_displacement, 0.004, 1e-15);
  const double grains = 2 * 4.0 / 3.0 * std::numbers::pi * kr * kr * kr;
  EXPECT_NEAR(solid_fraction(sys, box), grains / (std::numbers::pi * kR * kR * 0.014), 1e-12);
}

}  // namespace
}  // namespace sable
