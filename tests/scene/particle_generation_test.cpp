// Grain generation: the size distributions against their closed forms, and placement without
// overlap inside the region for a wide (1:10) distribution.
#include "sable/scene/particle_generation.hpp"

#include "sable/core/error.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include <cmath>

namespace sable {
namespace {

// Mass (∝ d³) of the grains with diameter below x, over all, for n stratified quantiles: the
// quadrature of the distribution, exact to O(1/n).
double mass_fraction_below(const SizeDistribution& s, double x, int n) {
  double below = 0.0, all = 0.0;
  for (int k = 0; k < n; ++k) {
    const double d = diameter_at(s, (k + 0.5) / n);
    all += d * d * d;
    if (d < x) below += d * d * d;
  }
  return below / all;
}

TEST(SizeDistribution, ByMassTheMassPassingRisesLinearlyWithTheDiameter) {
  const SizeDistribution s{0.4e-3, 4.0e-3, SizeDistribution::Weighting::mass};
  for (const double x : {0.8e-3, 1.5e-3, 2.2e-3, 3.5e-3})
    EXPECT_NEAR(mass_fraction_below(s, x, 200000), (x - 0.4e-3) / 3.6e-3, 1e-3) << "d = " << x;
  EXPECT_DOUBLE_EQ(diameter_at(s, 0.0), 0.4e-3);
  EXPECT_NEAR(diameter_at(s, 1.0 - 1e-16), 4.0e-3, 1e-12);
}

TEST(SizeDistribution, ByNumberTheMedianIsTheMidDiameter) {
  const SizeDistribution s{1e-3, 3e-3};
  EXPECT_DOUBLE_EQ(diameter_at(s, 0.5), 2e-3);
  // By mass the median by number sits near the small end: F(d) = (a⁻² − d⁻²)/(a⁻² − b⁻²) = ½.
  const SizeDistribution m{1e-3, 10e-3, SizeDistribution::Weighting::mass};
  EXPECT_NEAR(diameter_at(m, 0.5), 1.0 / std::sqrt(1e6 - 0.5 * (1e6 - 1e4)), 1e-15);
}

TEST(SizeDistribution, ASieveCurveGivesItsMassFractionPassingAtEveryDiameter) {
  // A size ratio of 5, half the mass below 2 mm, a gap-graded stretch (no mass from 3 to 4 mm).
  SizeDistribution s;
  s.passing = {{1e-3, 0.0}, {2e-3, 0.5}, {3e-3, 0.8}, {4e-3, 0.8}, {5e-3, 1.0}};
  s.min_diameter = 1e-3;
  s.max_diameter = 5e-3;
  for (const auto& [d, p] : s.passing)
    if (d > 1e-3 && d < 5e-3) {
      EXPECT_NEAR(mass_fraction_below(s, d, 400000), p, 2e-3) << "d = " << d;
    }
  // Between knots the fraction is linear in d.
  EXPECT_NEAR(mass_fraction_below(s, 1.5e-3, 400000), 0.25, 2e-3);
  EXPECT_NEAR(mass_fraction_below(s, 4.5e-3, 400000), 0.9, 2e-3);
  for (int k = 0; k < 1000; ++k) {
    const double d = diameter_at(s, (k + 0.5) / 1000);
    EXPECT_TRUE(d >= 1e-3 && d <= 5e-3) << d;
    EXPECT_FALSE(d > 3e-3 + 1e-12 && d < 4e-3 - 1e-12) << "no grain in the gap: " << d;
  }
  // mean_cube_diameter is the mean of d³ over the number distribution.
  double sum = 0.0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) sum += std::pow(diameter_at(s, (k + 0.5) / n), 3);
  EXPECT_NEAR(mean_cube_diameter(s) / (sum / n), 1.0, 1e-3);
}

TEST(GenerateSpheres, AOneToTenGradingFillsABoxWithoutOverlap) {
  const BoxRegion box{{0, 0, 0}, {0.02, 0.02, 0.02}};
  const SizeDistribution s{0.3e-3, 3e-3, SizeDistribution::Weighting::mass};
  const auto g = generate_spheres(box, s, 4000, 5, 2000, "test");
  ASSERT_EQ(g.size(), 4000u);
  int large = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto& a = g[i];
    EXPECT_GE(a.position.x - a.radius, 0.0);
    EXPECT_LE(a.position.z + a.radius, 0.02);
    if (a.radius > 1e-3) ++large;
    for (std::size_t j = i + 1; j < g.size(); ++j) {
      const double s2 = (a.radius + g[j].radius) * (a.radius + g[j].radius);
      ASSERT_GE(norm2(a.position - g[j].position), s2) << "grains " << i << " and " << j << " overlap";
    }
  }
  EXPECT_GT(large, 0);
  EXPECT_LT(large, 120);  // d > 2 mm: (1/2² − 1/3²)/(1/0.3² − 1/3²) = 1.3 % of the grains by number, ~51
}

// 1e8 grains of 1 mm (the count's largest allowed value) in a 1 cm box, which holds at most
// 0.64 × 1e-6 m³ / 5.2e-10 m³ ≈ 1222 of them: refused at once, with that figure, before the radii
// (800 MB) or any placement attempt.
TEST(GenerateSpheres, ACountThatCannotFitTheRegionIsRefusedBeforeAnythingIsAllocated) {
  const BoxRegion box{{0, 0, 0}, {0.01, 0.01, 0.01}};
  const SizeDistribution s{1e-3, 1e-3};
  const auto start = std::chrono::steady_clock::now();
  try {
    generate_spheres(box, s, 100'000'000, 1, 1000, "test.yaml: particles.0.generate");
    FAIL() << "no refusal";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("test.yaml: particles.0.generate: 100000000 grains"), std::string::npos) << m;
    EXPECT_NE(m.find("at most 1.22e+03"), std::string::npos) << m;
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_EQ(generate_spheres(box, s, 100, 1, 1000, "test").size(), 100u) << "a count that fits is placed";
}

}  // namespace
}  // namespace sable
