// The per-step guard and the containment check: a state that cannot go on stops the run with the
// grain, the quantity and where it is; a deep overlap is warned once and the run goes on.
#include "sable/sim/step_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/test_system.hpp"

namespace sable {
namespace {

const double kR = 1.5e-3;

test::SystemBuilder soft_linear(double stiffness) {
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", "spring", "none");
  b.all_pairs([stiffness](PairProperties& p) {
    p.normal_stiffness = stiffness;
    p.restitution = 0.9;
  });
  return b;
}

// Steps until the guard stops the run; the report, or "" if it never did.
std::string failure_within(Simulation& sim, int steps) {
  try {
    for (int s = 0; s < steps; ++s) sim.step();
  } catch (const StepFailure& e) {
    return e.what();
  }
  return "";
}

TEST(StepGuard, NonFiniteVelocityStopsTheNextStepNamingTheGrain) {
  test::SystemBuilder b = soft_linear(1e4);
  b.grain(0, kR, {0, 0, 0}).grain(0, kR, {0.01, 0, 0});
  Simulation sim(b.build(), 1e-4);
  sim.setup();
  sim.system().particles.velocity[test::index_of(sim.system(), 1)].y = std::numeric_limits<double>::quiet_NaN();
  const std::string e = failure_within(sim, 1);
  EXPECT_NE(e.find("non-finite position or velocity: particle 1"), std::string::npos) << e;
  EXPECT_NE(e.find("at step 0"), std::string::npos) << e;
}

TEST(StepGuard, NonFiniteForceIsCaughtWithinTwoSteps) {
  test::SystemBuilder b = soft_linear(1e4);
  b.grain(0, kR, {0, 0, 0});
  Simulation sim(b.build(), 1e-4);
  sim.setup();
  sim.system().particles.torque[0].x = std::numeric_limits<double>::infinity();  // as a broken law would leave it
  const std::string e = failure_within(sim, 2);
  EXPECT_NE(e.find("non-finite angular velocity"), std::string::npos) << e;
}

TEST(StepGuard, RunawaySpeedIsStoppedAboveTheAllowedTravelPerStepAndNotBelow) {
  // 0.1 R per step at dt = 1e-6 s is 150 m/s for R = 1.5 mm.
  for (const double speed : {140.0, 160.0}) {
    test::SystemBuilder b = soft_linear(1e4);
    b.grain(0, kR, {0, 0, 0}).grain(0, kR, {-0.5, 0, 0}, {speed, 0, 0});
    b.sys.domain_lo = {-1, -1, -1};
    b.sys.domain_hi = {1, 1, 1};
    Simulation sim(b.build(), 1e-4);
    sim.setup();
    const std::string e = failure_within(sim, 3);
    if (speed < 150.0) {
      EXPECT_EQ(e, "");
    } else {
      EXPECT_NE(e.find("runaway speed: particle 1"), std::string::npos) << e;
      EXPECT_NE(e.find("allowed: 0.1, key guard.max_travel"), std::string::npos) << e;
    }
  }
}

// A spin whose square overflows a double is finite component by component: it is reported as a
// runaway spin, not as a speed that travels a fraction of the radius.
TEST(StepGuard, ASpinBeyondADoublesSquareIsReportedAsARunawaySpin) {
  test::SystemBuilder b = soft_linear(1e4);
  b.grain(0, kR, {0, 0, 0}, {}, {1e200, 0, 0});
  Simulation sim(b.build(), 1e-4);
  sim.setup();
  const std::string e = failure_within(sim, 1);
  EXPECT_NE(e.find("runaway spin: angular velocity (1e+200, 0, 0) rad/s"), std::string::npos) << e;
  EXPECT_EQ(e.find("runaway speed"), std::string::npos) << e;
}

TEST(StepGuard, OfSeveralFailingGrainsTheSmallestIdIsReported) {
  test::SystemBuilder b = soft_linear(1e4);
  for (int i = 0; i < 6; ++i) b.grain(0, kR, {0.01 * i, 0, 0});
  Simulation sim(b.build(), 1e-4);
  sim.setup();
  for (const int id : {5, 3, 4}) sim.system().particles.velocity[test::index_of(sim.system(), id)] = {1e6, 0, 0};
  const std::string e = failure_within(sim, 1);
  EXPECT_NE(e.find("particle 3 "), std::string::npos) << e;
}

TEST(Containment, GrainThroughASoftFloorIsReportedWithItsIdAndTheWall) {
  // Linear k = 10 N/m: a 1 m/s impact would need an overlap of v √(m/k) = 1.9 mm > R, so the
  // grain's centre goes past the floor's surface.
  test::SystemBuilder b = soft_linear(10.0);
  b.grain(0, kR, {0.02, 0, 0}).grain(0, kR, {0, 0, 2 * kR}, {0, 0, -1.0});
  b.wall("floor", Plane{{0, 0, 0}, {0, 0, 1}}, 1);
  b.sys.domain_lo = {-0.05, -0.05, -0.05};
  b.sys.domain_hi = {0.05, 0.05, 0.05};
  Simulation sim(b.build(), 2e-4);
  sim.setup();
  const std::string e = failure_within(sim, 10000);
  EXPECT_NE(e.find("particle 1 "), std::string::npos) << e;
  EXPECT_NE(e.find("past the surface of wall 'floor'"), std::string::npos) << e;
  EXPECT_LT(sim.system().particles.position[test::index_of(sim.system(), 1)].z, 0.0);  // it is through: at most skin/2 past
}

TEST(Containment, GrainLeavingTheDomainIsReportedWithPositionAndDomain) {
  test::SystemBuilder b = soft_linear(1e4);
  b.grain(0, kR, {0, 0, 0}, {5.0, 0, 0});
  b.sys.domain_lo = {-0.01, -0.01, -0.01};
  b.sys.domain_hi = {0.01, 0.01, 0.01};
  Simulation sim(b.build(), 1e-4);
  sim.setup();
  const std::string e = failure_within(sim, 10000);
  EXPECT_NE(e.find("particle 0 "), std::string::npos) << e;
  EXPECT_NE(e.find("left the domain [-0.01, 0.01]"), std::string::npos) << e;
  EXPECT_GT(sim.system().particles.position[0].x, 0.01);
}

TEST(OverlapWarning, HeadOnHertzImpactPastFivePercentIsWarnedOnceAndStaysFinite) {
  // Glass beads (R = 1.5 mm, E = 62 GPa) meeting at 60 m/s: Hertz gives δmax ≈ 5.7 % of R
  // (δ = (15 m* v² / (16 E* √R*))^(2/5)).
  for (const double v : {20.0, 30.0}) {
    test::SystemBuilder b({test::glass()}, "hertz", "spring", "none");
    b.all_pairs([](PairProperties& p) { p.restitution = 0.9; });
    b.grain(0, kR, {-kR - 1e-5, 0, 0}, {v, 0, 0}).grain(0, kR, {kR + 1e-5, 0, 0}, {-v, 0, 0});
    System sys = b.build();
    sys.dt = 2e-9;
    Simulation sim(std::move(sys), 1e-4);
    sim.setup();
    double deepest = 0.0;
    for (int s = 0; s < 6000; ++s) {
      sim.step();
      const auto& p = sim.system().particles;
      deepest = std::max(deepest, (2 * kR - norm(p.position[0] - p.position[1])) / kR);
    }
    const auto& p = sim.system().particles;
    ASSERT_TRUE(std::isfinite(p.velocity[0].x) && std::isfinite(p.velocity[1].x));
    EXPECT_GT(norm(p.position[0] - p.position[1]), 2 * kR);  // they came apart
    EXPECT_LT(std::abs(p.velocity[0].x), v);                 // and lost energy to the dashpot
    if (v > 25.0) {
      EXPECT_GT(deepest, 0.05);
      ASSERT_EQ(sim.warnings().size(), 1u);
      EXPECT_NE(sim.warnings()[0].find("% of the radius (warned past 5 %"), std::string::npos) << sim.warnings()[0];
    } else {
      EXPECT_LT(deepest, 0.05);
      EXPECT_TRUE(sim.warnings().empty());
    }
  }
}

}  // namespace
}  // namespace sable
