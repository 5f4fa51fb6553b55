// The study's eq. 7 at its own K_t = 0.6e6 N s/m and dt = 1e-6 s: the implicit viscous branch
// must not chatter (the sliding velocity never flips sign from step to step) and must stay stable.
#include <gtest/gtest.h>

#include <cmath>

#include "sable/sim/measure.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

// Glass on steel with eq. 7 at the study's K_t and K_n (seed Table 1) and friction mu.
test::SystemBuilder study_friction(double mu) {
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", "regularized", "none");
  b.all_pairs([mu](PairProperties& p) {
    p.friction = mu;
    p.tangential_viscosity = 0.6e6;
    p.normal_stiffness = 1e6;
  });
  return b;
}

TEST(RegularizedFriction, StudyViscosityAndTimeStepSlidingVelocityDoesNotChatter) {
  const double r = 1.5e-3;
  test::SystemBuilder b = study_friction(0.15);
  // A grain thrown along a plate: it slides, then rolls; its contact-point velocity must decay
  // monotonically, never reversing.
  b.grain(0, r, {0, 0, r - 3.6e-10}, {0.05, 0, 0}).wall("plate", Plane{{0, 0, 0}, {0, 0, 1}}, 1);
  System sys = b.build();
  sys.gravity = {0, 0, -9.81};
  sys.dt = 1e-6;  // seed §2.2
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  const auto& p = sim.system().particles;
  double last = p.velocity[0].x - p.angular_velocity[0].y * r;
  int flips = 0;
  for (int s = 0; s < 20000; ++s) {
    sim.step();
    const double slip = p.velocity[0].x - p.angular_velocity[0].y * r;
    if (slip * last < 0.0 && std::abs(slip) > 1e-9) ++flips;
    EXPECT_LE(std::abs(slip), std::abs(last) + 1e-12) << "step " << s;
    last = slip;
  }
  EXPECT_EQ(flips, 0);
  EXPECT_LT(std::abs(last), 1e-6);  // rolling reached
  EXPECT_TRUE(std::isfinite(p.velocity[0].x));
}

TEST(RegularizedFriction, GrainClampedBetweenTwoPlatesStopsWithoutReversing) {
  // Two stiff contacts act on the same sliding velocity. If each removed the whole slip on its own
  // the pair would reverse it every step (v → −v); the scheme shares the correction among a
  // grain's contacts, so the slip decays without changing sign. Rotation held fixed: pure sliding.
  const double r = 1.5e-3;
  test::SystemBuilder b = study_friction(0.3);
  b.grain(0, r, {0, 0, r}, {0.01, 0, 0});
  b.wall("floor", Plane{{0, 0, 1e-6}, {0, 0, 1}}, 1).wall("lid", Plane{{0, 0, 2 * r - 1e-6}, {0, 0, -1}}, 1);
  System sys = b.build();
  sys.particles.inv_inertia[0] = 0.0;
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  const auto& p = sim.system().particles;
  double last = p.velocity[0].x;
  int flips = 0;
  for (int s = 0; s < 200; ++s) {
    sim.step();
    if (p.velocity[0].x * last < 0.0) ++flips;
    last = p.velocity[0].x;
  }
  EXPECT_EQ(flips, 0);
  EXPECT_LT(std::abs(last), 1e-6);
}

TEST(RegularizedFriction, StudyViscosityInACollapsingPileInjectsNoEnergy) {
  // A 6 × 6 stack of touching grains collapsing on a plate: many simultaneous frictional contacts,
  // the case where an explicit K_t explodes. The mechanical energy (kinetic + potential + elastic)
  // may only decrease.
  const double r = 1.5e-3;
  test::SystemBuilder b = study_friction(0.3);
  for (int k = 0; k < 6; ++k)
    for (int q = 0; q < 6; ++q) b.grain(0, r, {(2 * q + 0.01 * k) * r, 0, r + 2 * k * r * 0.9999});
  b.wall("floor", Plane{{0, 0, 0}, {0, 0, 1}}, 1);
  System sys = b.build();
  sys.gravity = {0, 0, -9.81};
  sys.domain_lo = {-0.1, -0.1, -0.01};
  sys.domain_hi = {0.1, 0.1, 0.1};
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  const auto e0 = measure(sim.system(), sim.neighbors()).energy;
  const double mech0 = e0.kinetic() + e0.gravity_potential + e0.elastic;
  double drop = 0.0;
  for (int s = 1; s <= 60000; ++s) {
    sim.step();
    if (s % 500 == 0) {
      const auto e = measure(sim.system(), sim.neighbors()).energy;
      const double mech = e.kinetic() + e.gravity_potential + e.elastic;
      ASSERT_TRUE(std::isfinite(mech));
      drop = std::max(drop, mech0 - e.gravity_potential);
      EXPECT_LE(mech, mech0 + 1e-3 * std::abs(e0.gravity_potential - e.gravity_potential) + 1e-12) << "step " << s;
    }
  }
  EXPECT_GT(drop, 0.0);  // the pile did collapse
}

}  // namespace
}  // namespace sable
