#include "sable/laws/normal_hertz.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sable/sim/time_step.hpp"
#include "support/impact.hpp"
#include "support/record.hpp"

namespace sable {
namespace {

TEST(HertzSpring, ElasticForceIsJohnsonFormula) {
  const Material a = test::glass(), b = test::steel();
  PairProperties pp = material_pair(a, b);
  // E* = [(1 − ν1²)/Y1 + (1 − ν2²)/Y2]⁻¹ (seed eq. 2)
  EXPECT_NEAR(pp.effective_young, 1.0 / ((1 - 0.0625) / 62e9 + (1 - 0.09) / 200e9), 1.0);
  const auto p = HertzSpring::Pair::from(pp);
  ContactGeometry g;
  g.gap = -1e-6;
  g.r_eff = 1.5e-3;
  g.m_eff = 1e-5;
  const double expected = 4.0 / 3.0 * pp.effective_young * std::sqrt(1.5e-3) * std::pow(1e-6, 1.5);
  EXPECT_NEAR(HertzSpring::force(p, g).elastic, expected, 1e-12 * expected);
  // Its potential: ∫F dδ = (8/15) E* √R* δ^{5/2}.
  EXPECT_NEAR(HertzSpring::elastic_energy(p, g), 0.4 * expected * 1e-6, 1e-20);
  // Mindlin: k_t = 8 G* √(R* δ).
  EXPECT_NEAR(HertzSpring::tangential_stiffness(p, g), 8 * pp.effective_shear * std::sqrt(1.5e-9), 1e-6);
}

struct HertzCase {
  const char* name;
  double density, young, poisson;  // of the grains
  double radius, speed;
  bool on_wall;
};

// Chung & Ooi (2011) tests 1 and 2 (physics.md): elastic Hertz impacts against Johnson's formulas.
class HertzImpact : public ::testing::TestWithParam<HertzCase> {};

TEST_P(HertzImpact, OverlapForceAndDurationMatchJohnsonWithinOnePercent) {
  const HertzCase c = GetParam();
  // The other body of Chung & Ooi test 2 is rigid: a modulus so large that E* is the sphere's alone.
  test::SystemBuilder b({{"grain", c.density, c.young, c.poisson}, {"rigid", 1.0, 1e25, 0.3}}, "hertz", "none", "none");
  b.all_pairs([](PairProperties& p) { p.restitution = 1.0; });
  const double r = c.radius, v = c.speed;
  if (c.on_wall) {
    b.grain(0, r, {r + 1e-7, 0, 0}, {-v, 0, 0}).wall("plate", Plane{{0, 0, 0}, {1, 0, 0}}, 1);
  } else {
    b.grain(0, r, {-r - 1e-7, 0, 0}, {0.5 * v, 0, 0}).grain(0, r, {r + 1e-7, 0, 0}, {-0.5 * v, 0, 0});
  }
  System sys = b.build();
  sys.domain_lo = {-4 * r, -4 * r, -4 * r};
  sys.domain_hi = {4 * r, 4 * r, 4 * r};
  const double m = sys.particles.mass(0);
  const double m_eff = c.on_wall ? m : 0.5 * m;
  const double r_eff = c.on_wall ? r : 0.5 * r;
  const double e_star = sys.pair_properties(0, c.on_wall ? 1 : 0).effective_young;
  const double tc = hertz_contact_duration(m_eff, r_eff, e_star, v);
  const double dmax = hertz_max_overlap(m_eff, r_eff, e_star, v);
  const double fmax = 4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(dmax, 1.5);
  sys.dt = tc / 2000;
  const auto res = test::run_impact(sys, v, 0.1 * r, c.on_wall);
  test::record("max overlap", res.max_overlap, dmax, "m");
  test::record("max force", res.max_force, fmax, "N");
  test::record("contact time", res.contact_time, tc, "s");
  test::record("rebound speed", res.speed_out, v, "m/s");
  EXPECT_NEAR(res.max_overlap, dmax, 0.01 * dmax);
  EXPECT_NEAR(res.max_force, fmax, 0.01 * fmax);
  EXPECT_NEAR(res.contact_time, tc, 0.01 * tc);
  EXPECT_NEAR(res.speed_out, v, 0.001 * v);  // elastic: no energy lost
}

INSTANTIATE_TEST_SUITE_P(
    ChungOoi, HertzImpact,
    ::testing::Values(HertzCase{"GlassSpheres", 2800, 48e9, 0.20, 0.010, 20.0, false},
                      HertzCase{"AluminiumOnWall", 2699, 70e9, 0.30, 0.10, 0.2, true}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(HertzImpact, ChungOoiReferenceFiguresHold) {
  // Test 1: two glass spheres R = 10 mm at ±10 m/s: Fmax ≈ 10.7 kN, δmax ≈ 274 µm, tc ≈ 40.3 µs.
  const Material g{"glass", 2800, 48e9, 0.20};
  const double e_star = 1.0 / (2 * (1 - 0.04) / 48e9);
  const double m = 2800 * 4.0 / 3.0 * M_PI * 1e-6;
  const double dmax = hertz_max_overlap(0.5 * m, 5e-3, e_star, 20.0);
  EXPECT_NEAR(dmax, 274e-6, 2e-6);
  EXPECT_NEAR(4.0 / 3.0 * e_star * std::sqrt(5e-3) * std::pow(dmax, 1.5), 10.7e3, 0.1e3);
  EXPECT_NEAR(hertz_contact_duration(0.5 * m, 5e-3, e_star, 20.0), 40.3e-6, 0.2e-6);
  (void)g;
}

// Tsuji's dashpot gives a restitution that depends little on speed but is not exactly the
// prescribed e; docs/validation.md lists the deviation this test measures.
TEST(HertzImpact, TsujiDashpotRestitutionIsWithinFivePercentOfPrescribed) {
  for (double e : {0.3, 0.5, 0.8}) {
    test::SystemBuilder b({test::glass()}, "hertz", "none", "none");
    b.all_pairs([&](PairProperties& p) { p.restitution = e; });
    const double r = 1.5e-3, v = 0.5;
    b.grain(0, r, {-r - 1e-7, 0, 0}, {0.5 * v, 0, 0}).grain(0, r, {r + 1e-7, 0, 0}, {-0.5 * v, 0, 0});
    System sys = b.build();
    sys.dt = 5e-9;
    const auto res = test::run_impact(sys, v, 1e-4, false);
    EXPECT_NEAR(res.speed_out / v, e, 0.05 * e) << "e = " << e;
    char q[48];
    std::snprintf(q, sizeof q, "restitution e=%.1f", e);
    test::record(q, res.speed_out / v, e, "-");
  }
}

}  // namespace
}  // namespace sable
