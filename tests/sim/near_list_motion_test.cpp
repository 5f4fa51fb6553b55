// The near list (neighbor/near_list.hpp) is an optimisation only: a run that uses it must have the
// bits of one that traverses the whole Verlet list at every step, also when the grains move fast
// enough for the near list to expire and be filtered again many times between two rebuilds. A
// near list kept past its validity misses the collisions of pairs that closed their gap.
#include <gtest/gtest.h>
#include <omp.h>

#include "sable/sim/forces.hpp"
#include "support/same_bits.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

using test::same_bits;

// 2744 grains of R = 1 mm on a lattice 2.2 R apart in a walled cube, at up to 0.5 m/s per axis:
// each grain closes its 0.2 mm gaps within a few hundred steps and collides, Hertz–Mindlin, under
// gravity. Skin 0.2 mm: a rebuild every ~100 steps, the near list's margin ≥ 10 µm.
Simulation make_gas(bool near_list) {
  constexpr double R = 1e-3, L = 14.5 * 2.2 * R;
  test::SystemBuilder b({test::glass()}, "hertz", "spring", "none");
  b.all_pairs([](PairProperties& p) { p.friction = 0.3; });
  RandomStream rng(7);
  b.lattice_gas(0, R, L, {14, 14, 14}, {14.5, 14.5, 14.5}, 0.5, rng);
  b.cube_walls(L, 0);
  System sys = b.build();
  sys.gravity = {0, 0, -9.81};
  sys.dt = 1e-6;
  Simulation sim(std::move(sys), 2e-4);
  if (!near_list) sim.neighbors().near() = NearPairs{};
  sim.setup();
  return sim;
}

TEST(NearListDeterminism, AGasCollidesWithTheBitsOfTheWholeListWhileTheNearListExpiresAndIsFilteredAgain) {
  if (!kBatchContacts) GTEST_SKIP() << "the near list serves the batched dry kernel, not built here";
  constexpr int kSteps = 1500;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  Simulation whole = make_gas(false);
  whole.advance(kSteps);
  omp_set_num_threads(2);
  Simulation near = make_gas(true);
  long touching = 0;  // contacts acting, summed over every 100th step
  for (int s = 0; s < kSteps; s += 100) {
    near.advance(100);
    for (const auto c : near.system().particles.contact_count) touching += c;
  }
  omp_set_num_threads(threads);
  EXPECT_GT(touching, 300) << "the grains collide";

  const NearPairs& n = near.neighbors().near();
  EXPECT_EQ(whole.neighbors().near().near_evaluations(), 0);
  EXPECT_GT(n.near_evaluations(), kSteps / 2) << "the near list stood in for most steps";
  EXPECT_GT(n.filters(), 2 * near.neighbors().rebuild_count()) << "it expired between rebuilds";

  const auto& a = whole.system().particles;
  const auto& b = near.system().particles;
  EXPECT_TRUE(same_bits(a.position, b.position));
  EXPECT_TRUE(same_bits(a.velocity, b.velocity));
  EXPECT_TRUE(same_bits(a.angular_velocity, b.angular_velocity));
  EXPECT_TRUE(same_bits(whole.neighbors().pairs().history, near.neighbors().pairs().history));
}

}  // namespace
}  // namespace sable
