// The deepest overlap a force evaluation reports to the guard: relative to the radius of the
// grain, over owned grains only, the smallest id among equals, and the same whichever thread saw
// which contact (a maximum merged in any order).
#include "sable/sim/deepest_overlap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sable {
namespace {

// Grains 10, 11, 12 of radii 1, 2, 1 mm owned; a ghost (id 13, radius 0.1 mm) after them.
ParticleStore three_grains_and_a_ghost() {
  ParticleStore p;
  p.add(10, 0, 1e-3, 2500, {0, 0, 0});
  p.add(11, 0, 2e-3, 2500, {0, 0, 0});
  p.add(12, 0, 1e-3, 2500, {0, 0, 0});
  p.add(13, 0, 1e-4, 2500, {0, 0, 0});
  p.set_owned(3);
  return p;
}

TEST(DeepestOverlap, IsTheOverlapOverTheRadiusOfTheGrainThatTouches) {
  const ParticleStore p = three_grains_and_a_ghost();
  DeepestOverlap d;
  d.offer(p, 1, 1e-5);  // 0.5 % of grain 11
  d.offer(p, 0, 8e-6);  // 0.8 % of grain 10
  EXPECT_DOUBLE_EQ(d.ratio, 8e-6 / 1e-3);
  EXPECT_EQ(d.id, 10);
}

TEST(DeepestOverlap, GhostsAreLeftToTheirOwner) {
  const ParticleStore p = three_grains_and_a_ghost();
  DeepestOverlap d;
  d.offer(p, 3, 5e-5);  // 50 % of the ghost: its own rank reports it
  EXPECT_EQ(d.ratio, 0.0);
  EXPECT_EQ(d.id, DeepestOverlap::kNone);
}

TEST(DeepestOverlap, NamesTheSmallestIdAmongEqualRatiosInAnyOrderAndIgnoresNaN) {
  const ParticleStore p = three_grains_and_a_ghost();
  DeepestOverlap a, b;
  a.offer(p, 2, 1e-5);
  a.offer(p, 0, std::numeric_limits<double>::quiet_NaN());
  b.offer(p, 0, 1e-5);
  DeepestOverlap ab = a, ba = b;
  ab.merge(b);
  ba.merge(a);
  for (const DeepestOverlap& d : {ab, ba}) {
    EXPECT_EQ(d.id, 10);
    EXPECT_EQ(d.ratio, 1e-5 / 1e-3);
  }
  DeepestOverlap empty;
  ab.merge(empty);
  EXPECT_EQ(ab.id, 10);
}

}  // namespace
}  // namespace sable
