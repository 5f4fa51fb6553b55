#include "sable/laws/normal_linear.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/impact.hpp"
#include "support/record.hpp"

namespace sable {
namespace {

ContactGeometry touching(double overlap, double rate, double m_eff) {
  ContactGeometry g;
  g.gap = -overlap;
  g.overlap_rate = rate;
  g.m_eff = m_eff;
  g.r_eff = 1e-3;
  return g;
}

TEST(LinearSpring, ElasticForceIsStiffnessTimesOverlap) {
  PairProperties pp;
  pp.normal_stiffness = 1e6;
  pp.restitution = 1.0;
  const auto p = LinearSpring::Pair::from(pp);
  EXPECT_DOUBLE_EQ(LinearSpring::force(p, touching(2e-6, 0.0, 1e-5)).elastic, 2.0);
  EXPECT_DOUBLE_EQ(LinearSpring::force(p, touching(2e-6, 0.3, 1e-5)).damping, 0.0);
  EXPECT_DOUBLE_EQ(LinearSpring::elastic_energy(p, touching(2e-6, 0.0, 1e-5)), 0.5 * 1e6 * 4e-12);
}

TEST(LinearSpring, DashpotIsCriticalFractionFromRestitution) {
  PairProperties pp;
  pp.normal_stiffness = 1e6;
  pp.restitution = 0.5;
  const auto p = LinearSpring::Pair::from(pp);
  const double l = std::log(0.5);
  const double zeta = -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
  const double m = 1.8e-5, rate = 0.1;
  EXPECT_NEAR(LinearSpring::force(p, touching(1e-6, rate, m)).damping, 2 * zeta * std::sqrt(1e6 * m) * rate, 1e-15);
  EXPECT_NEAR(restitution_from_damping_ratio(damping_ratio_from_restitution(0.37)), 0.37, 1e-14);
}

TEST(LinearSpring, LimitedDashpotNeverPulls) {
  PairProperties pp;
  pp.restitution = 0.2;
  pp.limit_damping = true;
  const auto p = LinearSpring::Pair::from(pp);
  const auto f = LinearSpring::force(p, touching(1e-9, -1.0, 1e-5));
  EXPECT_GE(f.total(), 0.0);
}

// A linear spring–dashpot collision ends with v_out/v_in = e exactly (up to time discretisation),
// lasting π / (ω0 √(1 − ζ²)).
class LinearRestitution : public ::testing::TestWithParam<double> {};

TEST_P(LinearRestitution, PrescribedRestitutionComesBackWithinOnePercent) {
  const double e = GetParam();
  const double v = 0.5, r = 1.5e-3;
  test::SystemBuilder b({test::glass()}, "linear", "none", "none");
  b.all_pairs([&](PairProperties& p) {
    p.restitution = e;
    p.normal_stiffness = 1e6;
  });
  b.grain(0, r, {-r - 1e-6, 0, 0}, {0.5 * v, 0, 0}).grain(0, r, {r + 1e-6, 0, 0}, {-0.5 * v, 0, 0});
  System sys = b.build();
  sys.dt = 2e-8;
  const auto res = test::run_impact(sys, v, 1e-4, false);
  test::record("restitution", res.speed_out / v, e, "-");
  EXPECT_NEAR(res.speed_out / v, e, 0.01 * e);
  const double m = sys.particles.mass(0), m_eff = 0.5 * m;
  const double zeta = damping_ratio_from_restitution(e);
  const double tc = std::numbers::pi / (std::sqrt(1e6 / m_eff) * std::sqrt(1 - zeta * zeta));
  test::record("contact time", res.contact_time, tc, "s");
  EXPECT_NEAR(res.contact_time, tc, 0.01 * tc);
}

INSTANTIATE_TEST_SUITE_P(FromPointTwoToOne, LinearRestitution, ::testing::Values(0.2, 0.4, 0.6, 0.8, 1.0));

}  // namespace
}  // namespace sable
