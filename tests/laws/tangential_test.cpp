#include <gtest/gtest.h>

#include <cmath>

#include "sable/laws/tangential_regularized.hpp"
#include "sable/laws/tangential_spring.hpp"

namespace sable {
namespace {

ContactGeometry sliding(const Vec3& vt, double inv_mt, double m_eff = 1e-5) {
  ContactGeometry g;
  g.normal = {0, 0, 1};
  g.gap = -1e-6;
  g.tangential_velocity = vt;
  g.inv_tangential_mass = inv_mt;
  g.m_eff = m_eff;
  return g;
}

TEST(RegularizedCoulomb, SoftViscosityGivesTheExplicitLawOfEquationSeven) {
  const RegularizedCoulomb::Pair p{0.3, 1.0};  // K_t dt / m_t = 1e-9: explicit limit
  const auto f = RegularizedCoulomb::force(p, sliding({1e-3, 0, 0}, 1e-3), 10.0, 0.0, 1e-6, nullptr);
  EXPECT_NEAR(f.x, -1e-3, 2e-12);  // K_t v_t / (1 + 1e-9)
  EXPECT_EQ(f.y, 0.0);
}

TEST(RegularizedCoulomb, CoulombCapIsMuTimesNormalLoad) {
  const RegularizedCoulomb::Pair p{0.3, 0.6e6};
  const auto f = RegularizedCoulomb::force(p, sliding({3.0, 4.0, 0}, 1e3), 2.0, 0.0, 1e-6, nullptr);
  EXPECT_NEAR(norm(f), 0.6, 1e-14);
  EXPECT_NEAR(f.x / f.y, 0.75, 1e-14);  // opposite to the sliding velocity
  EXPECT_LT(f.x, 0.0);
}

TEST(RegularizedCoulomb, StiffViscosityNeverReversesTheSlidingVelocityInOneStep) {
  // The study's K_t and dt on a 3 mm bead: the implicit force stops the slip, an explicit one
  // (K_t v_t) would reverse it ~6e4-fold.
  const double m = 2546 * 4.0 / 3.0 * M_PI * std::pow(1.5e-3, 3), dt = 1e-6;
  const double inv_mt = 3.5 / m;  // one grain on a wall: 1/m + R²/I = 7/(2m)
  const RegularizedCoulomb::Pair p{0.3, 0.6e6};
  const Vec3 vt{1e-4, 0, 0};
  const auto f = RegularizedCoulomb::force(p, sliding(vt, inv_mt), 1e3, 0.0, dt, nullptr);
  const double v_after = vt.x + dt * f.x * inv_mt;
  EXPECT_GE(v_after, 0.0);
  EXPECT_LT(v_after, 1e-3 * vt.x);
}

TEST(TangentialSpring, ElasticBelowTheConeThenSlidesOnIt) {
  const TangentialSpring::Pair p{0.5, 0.0};
  double xi[3] = {0, 0, 0};
  const double kt = 1e5, dt = 1e-6;
  // Sticking: ξ = Σ v dt, F = −k_t ξ.
  for (int s = 0; s < 10; ++s) TangentialSpring::force(p, sliding({1e-2, 0, 0}, 1e3), 1.0, kt, dt, xi);
  EXPECT_NEAR(xi[0], 1e-7, 1e-20);
  const auto f = TangentialSpring::force(p, sliding({0, 0, 0}, 1e3), 1.0, kt, dt, xi);
  EXPECT_NEAR(f.x, -kt * 1e-7, 1e-15);
  // Sliding: capped at μ F_n, spring cut back to the cone.
  for (int s = 0; s < 1000; ++s) TangentialSpring::force(p, sliding({1e-2, 0, 0}, 1e3), 1.0, kt, dt, xi);
  const auto g = TangentialSpring::force(p, sliding({1e-2, 0, 0}, 1e3), 1.0, kt, dt, xi);
  EXPECT_NEAR(norm(g), 0.5, 1e-12);
  EXPECT_NEAR(kt * xi[0], 0.5, 1e-12);
  EXPECT_NEAR(TangentialSpring::elastic_energy(p, kt, xi), 0.5 * 0.25 / kt, 1e-15);
}

TEST(TangentialSpring, SpringTurnsWithTheContactPlaneKeepingItsLength) {
  const TangentialSpring::Pair p{10.0, 0.0};
  double xi[3] = {1e-6, 0, 0};
  ContactGeometry g = sliding({0, 0, 0}, 1e3);
  g.normal = {std::sqrt(0.5), 0, std::sqrt(0.5)};
  TangentialSpring::force(p, g, 1.0, 1e5, 1e-6, xi);
  EXPECT_NEAR(std::sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]), 1e-6, 1e-18);
  EXPECT_NEAR(xi[0] * g.normal.x + xi[2] * g.normal.z, 0.0, 1e-18);
  TangentialSpring::flip(xi);
  EXPECT_LT(xi[0], 0.0);
}

}  // namespace
}  // namespace sable
