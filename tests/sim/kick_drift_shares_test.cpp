// The kick-drift pass on the traversal's shares of the grains (sim/integrator.hpp, kick_drift's
// shares): whichever thread moves a grain, and however the grains are split, the same bits.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "sable/sim/integrator.hpp"
#include "support/same_bits.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

using test::same_bits;

// The jostled box of 2548 grains (test::jostled_box), stepped until the contacts have histories
// of every age.
Simulation jostled_lattice() {
  Simulation sim(test::jostled_box(), 2e-5);
  sim.setup();
  for (int s = 0; s < 50; ++s) sim.step();
  return sim;
}

class KickDriftShares : public ::testing::Test {
 protected:
  void SetUp() override {
    omp_set_num_threads(2);
    if (omp_get_max_threads() != 2) GTEST_SKIP() << "needs two OpenMP threads";
  }
  void TearDown() override { omp_set_num_threads(threads_before_); }
  int threads_before_ = omp_get_max_threads();
};

struct Moved {
  std::vector<Vec3> x, v, w;
  DriftPass pass;
};

Moved kick_drift_with(const Simulation& sim, std::span<const std::uint32_t> shares) {
  System sys = sim.system();
  const DriftPass pass = kick_drift(sys, 0.5 * sys.dt, 0.5 * sys.dt, sys.dt, 0.0, GrainScan::travel2(sys.guard, sys.dt), shares);
  return {sys.particles.position, sys.particles.velocity, sys.particles.angular_velocity, pass};
}

void expect_same(const Moved& a, const Moved& b) {
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.v, b.v));
  EXPECT_TRUE(same_bits(a.w, b.w));
  EXPECT_EQ(std::memcmp(&a.pass.drift2, &b.pass.drift2, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.pass.speed2, &b.pass.speed2, sizeof(double)), 0);
  EXPECT_EQ(a.pass.scan.first_fault, b.pass.scan.first_fault);
}

TEST_F(KickDriftShares, EveryGrainMovesTheSameWhicheverThreadMovesIt) {
  const Simulation sim = jostled_lattice();
  const auto n = static_cast<std::uint32_t>(sim.system().particles.owned());
  ASSERT_GE(n, 2048u);
  const Moved halves = kick_drift_with(sim, {});
  EXPECT_GT(halves.pass.drift2, 0.0);
  EXPECT_GT(halves.pass.speed2, 0.0);
  // The traversal's shares, a lopsided split, one thread with none, and shares past the owned
  // grains (a rank's shares also cover its ghosts).
  expect_same(halves, kick_drift_with(sim, sim.neighbors().plan().share_edge));
  expect_same(halves, kick_drift_with(sim, std::vector<std::uint32_t>{0, n / 7, n}));
  expect_same(halves, kick_drift_with(sim, std::vector<std::uint32_t>{0, 0, n}));
  expect_same(halves, kick_drift_with(sim, std::vector<std::uint32_t>{0, n / 2, n + 100}));
  // Shares that miss grains (a plan older than the particles) or are for another thread count
  // are not used.
  expect_same(halves, kick_drift_with(sim, std::vector<std::uint32_t>{0, 10, 20}));
  expect_same(halves, kick_drift_with(sim, std::vector<std::uint32_t>{0, n / 3, 2 * n / 3, n}));
  omp_set_num_threads(1);
  expect_same(halves, kick_drift_with(sim, {}));
}

}  // namespace
}  // namespace sable
