// A solid sphere on an incline (gravity tilted by θ, the plane horizontal): it rolls without
// slipping, a = 5/7 g sin θ and v = ωR, while tan θ ≤ 7/2 μ, and slips beyond, a = g (sin θ − μ cos θ).
// With its rotation held fixed it slides exactly when tan θ > μ. Both tangential laws.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "support/record.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

struct Motion {
  double acceleration;  // m/s², along the slope
  double slip;          // |v − ωR| at the end, m/s
  double speed;         // m/s at the end
};

Motion slide(const std::string& tangential, double theta_deg, bool fixed_rotation) {
  const double th = theta_deg * M_PI / 180.0, g = 9.81, mu = 0.3, r = 1.5e-3;
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", tangential, "none");
  b.all_pairs([&](PairProperties& p) {
    p.friction = mu;
    p.restitution = 0.5;
    p.normal_stiffness = 1e6;
  });
  // Start at the equilibrium overlap m g cos θ / K_n, so that the grain does not bounce.
  const double m = 2546 * 4.0 / 3.0 * M_PI * r * r * r;
  b.grain(0, r, {0, 0, r - m * g * std::cos(th) / 1e6}).wall("slope", Plane{{0, 0, 0}, {0, 0, 1}}, 1);
  System sys = b.build();
  sys.gravity = {g * std::sin(th), 0.0, -g * std::cos(th)};
  sys.domain_lo = {-0.1, -0.1, -0.01};
  sys.domain_hi = {0.5, 0.1, 0.1};
  if (fixed_rotation) sys.particles.inv_inertia[0] = 0.0;
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  const auto& p = sim.system().particles;
  double v1 = 0.0;
  for (int s = 1; s <= 40000; ++s) {
    sim.step();
    if (s == 10000) v1 = p.velocity[0].x;
  }
  const double a = (p.velocity[0].x - v1) / (30000 * sim.system().dt);
  // Rolling in +x about +y: contact point velocity v − ω_y R.
  return {a, std::abs(p.velocity[0].x - p.angular_velocity[0].y * r), p.velocity[0].x};
}

class Incline : public ::testing::TestWithParam<std::string> {};

TEST_P(Incline, RollsWithoutSlippingBelowTheThreshold) {
  const double th = 20 * M_PI / 180;  // tan θ = 0.36 ≤ 7/2 μ = 1.05
  const Motion m = slide(GetParam(), 20, false);
  test::record("acceleration, rolling at 20 deg", m.acceleration, 5.0 / 7.0 * 9.81 * std::sin(th), "m/s2");
  test::record("slip speed over speed", m.slip / m.speed, 0.0, "-");
  EXPECT_NEAR(m.acceleration, 5.0 / 7.0 * 9.81 * std::sin(th), 0.01 * 5.0 / 7.0 * 9.81 * std::sin(th));
  EXPECT_LT(m.slip, 1e-3 * m.speed);
}

TEST_P(Incline, SlipsAboveTheThreshold) {
  const double th = 55 * M_PI / 180;  // tan θ = 1.43 > 1.05
  const Motion m = slide(GetParam(), 55, false);
  const double expected = 9.81 * (std::sin(th) - 0.3 * std::cos(th));
  test::record("acceleration, slipping at 55 deg", m.acceleration, expected, "m/s2");
  EXPECT_NEAR(m.acceleration, expected, 0.01 * expected);
  EXPECT_GT(m.slip, 0.1 * m.speed);
}

TEST_P(Incline, WithRotationFixedItSticksBelowMu) {
  const Motion m = slide(GetParam(), 15, true);  // tan θ = 0.27 < μ
  test::record("acceleration, rotation fixed at 15 deg", m.acceleration, 0.0, "m/s2");
  EXPECT_LT(std::abs(m.acceleration), 1e-3);
  EXPECT_LT(std::abs(m.speed), 1e-4);
}

TEST_P(Incline, WithRotationFixedItSlidesAboveMu) {
  const double th = 20 * M_PI / 180;  // tan θ = 0.36 > μ
  const Motion m = slide(GetParam(), 20, true);
  const double expected = 9.81 * (std::sin(th) - 0.3 * std::cos(th));
  test::record("acceleration, rotation fixed at 20 deg", m.acceleration, expected, "m/s2");
  EXPECT_NEAR(m.acceleration, expected, 0.01 * expected);
}

INSTANTIATE_TEST_SUITE_P(BothTangentialLaws, Incline, ::testing::Values("regularized", "spring"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace sable
