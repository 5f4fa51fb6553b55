#include <gtest/gtest.h>

#include <cmath>

#include "sable/laws/cohesion_capillary.hpp"
#include "sable/laws/cohesion_constant.hpp"
#include "sable/laws/cohesion_linear.hpp"

namespace sable {
namespace {

ContactGeometry at_gap(double gap, double r1, double r2) {
  ContactGeometry g;
  g.gap = gap;
  g.r_small = std::min(r1, r2);
  g.r_large = std::max(r1, r2);
  return g;
}

CapillaryBridge::Pair bridge(double volume, double theta) { return {0.073, theta, volume}; }

// Reference values of seed eq. 4 with YADE's Soulié coefficients, evaluated independently
// (python, double precision) for γ = 0.073 N/m.
TEST(CapillaryBridge, ForceGapCurveEqualsSouliéFormula) {
  EXPECT_NEAR(CapillaryBridge::soulie_force(0.073, 0.0, 2.8e-10, 1.5e-3, 1.5e-3, 0.0), 5.926924274509765e-4, 1e-15);
  EXPECT_NEAR(CapillaryBridge::soulie_force(0.073, 0.0, 2.8e-10, 1.5e-3, 1.5e-3, 1e-4), 4.565568369399838e-4, 1e-15);
  EXPECT_NEAR(CapillaryBridge::soulie_force(0.073, 0.3, 1e-10, 1.4e-3, 1.6e-3, 5e-5), 4.554334028540539e-4, 1e-15);
  // The curve decreases monotonically with the gap.
  double last = 1.0;
  for (double d = 0.0; d < 6e-4; d += 1e-5) {
    const double f = CapillaryBridge::soulie_force(0.073, 0.0, 2.8e-10, 1.5e-3, 1.5e-3, d);
    EXPECT_LT(f, last);
    last = f;
  }
}

TEST(CapillaryBridge, RuptureDistanceIsLianFormula) {
  EXPECT_NEAR(CapillaryBridge::rupture_distance(2.8e-10, 0.0), 6.542132620377182e-4, 1e-15);
  EXPECT_NEAR(CapillaryBridge::rupture_distance(1e-10, 0.3), 5.337827158654698e-4, 1e-15);
}

TEST(CapillaryBridge, ForceInContactIsHeldAtZeroGapValue) {
  const auto p = bridge(2.8e-10, 0.0);
  double volume = 0.0;
  const double f0 = CapillaryBridge::force(p, at_gap(0.0, 1.5e-3, 1.5e-3), &volume);
  EXPECT_EQ(volume, 2.8e-10);
  EXPECT_EQ(CapillaryBridge::force(p, at_gap(-1e-6, 1.5e-3, 1.5e-3), &volume), f0);
  EXPECT_EQ(CapillaryBridge::force(p, at_gap(-1e-4, 1.5e-3, 1.5e-3), &volume), f0);
}

TEST(CapillaryBridge, BreaksAtRuptureDistanceAndReformsOnlyAtContact) {
  const auto p = bridge(2.8e-10, 0.0);
  const double d_rupt = CapillaryBridge::rupture_distance(2.8e-10, 0.0);
  double volume = 0.0;
  // No bridge before the first contact, however close.
  EXPECT_EQ(CapillaryBridge::force(p, at_gap(1e-9, 1.5e-3, 1.5e-3), &volume), 0.0);
  EXPECT_EQ(volume, 0.0);
  CapillaryBridge::force(p, at_gap(-1e-7, 1.5e-3, 1.5e-3), &volume);
  // Alive up to D_rupt, with about 0.2 F(0) just before it (physics.md): the force jumps to zero.
  const double f_before = CapillaryBridge::force(p, at_gap(0.999 * d_rupt, 1.5e-3, 1.5e-3), &volume);
  EXPECT_GT(f_before, 0.1 * CapillaryBridge::soulie_force(0.073, 0, 2.8e-10, 1.5e-3, 1.5e-3, 0));
  EXPECT_EQ(CapillaryBridge::force(p, at_gap(1.001 * d_rupt, 1.5e-3, 1.5e-3), &volume), 0.0);
  EXPECT_EQ(volume, 0.0);
  // Coming back inside D_rupt does not re-form it; contact does.
  EXPECT_EQ(CapillaryBridge::force(p, at_gap(0.5 * d_rupt, 1.5e-3, 1.5e-3), &volume), 0.0);
  EXPECT_GT(CapillaryBridge::force(p, at_gap(-1e-8, 1.5e-3, 1.5e-3), &volume), 0.0);
}

TEST(LinearCohesion, FallsLinearlyFromFZeroToNothingAtDZero) {
  const LinearCohesion::Pair p{4e-3, 6e-4};
  EXPECT_EQ(LinearCohesion::force(p, at_gap(-1e-5, 1e-3, 1e-3), nullptr), 4e-3);
  EXPECT_EQ(LinearCohesion::force(p, at_gap(0.0, 1e-3, 1e-3), nullptr), 4e-3);
  // seed eq. 5: F = (F°/D°) D − F° (attraction F°(1 − D/D°)).
  EXPECT_NEAR(LinearCohesion::force(p, at_gap(1.5e-4, 1e-3, 1e-3), nullptr), 3e-3, 1e-18);
  EXPECT_EQ(LinearCohesion::force(p, at_gap(6e-4, 1e-3, 1e-3), nullptr), 0.0);
  EXPECT_EQ(LinearCohesion::force(p, at_gap(7e-4, 1e-3, 1e-3), nullptr), 0.0);
}

TEST(ConstantCohesion, IsConstantInsideDZeroAndZeroBeyond) {
  const ConstantCohesion::Pair p{4e-3, 6e-4};
  EXPECT_EQ(ConstantCohesion::force(p, at_gap(-1e-5, 1e-3, 1e-3), nullptr), 4e-3);
  EXPECT_EQ(ConstantCohesion::force(p, at_gap(5.99e-4, 1e-3, 1e-3), nullptr), 4e-3);
  EXPECT_EQ(ConstantCohesion::force(p, at_gap(6e-4, 1e-3, 1e-3), nullptr), 0.0);
}

}  // namespace
}  // namespace sable
