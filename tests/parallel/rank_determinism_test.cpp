// The same system on any number of ranks gives the same bits as on one: every particle's
// position, velocity, spin, force and water, every contact history, the wall forces and the
// energy balance, after many steps through rebuilds, while grains migrate between ranks and
// liquid bridges form and break across rank boundaries. Run under mpirun by ctest over
// ranks × threads (tests/CMakeLists.txt); each run compares itself with a one-rank run of the
// same system that every rank makes on its own (Comm::self()). Every rank also keeps the near
// list's schedule of the one-rank run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>

#include "sable/scene/particle_generation.hpp"
#include "sable/sim/measure.hpp"
#include "sable/sim/time_step.hpp"
#include "sable/sim/wetting.hpp"
#include "support/rank_outcome.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

using test::expect_same_as_one_rank;
using test::Outcome;
using test::Repartition;
using test::run;
using test::work_balance;

// Grains in a box with velocities that carry them across any partition, settling under gravity;
// wet with water from the grains, so bridges form, break and hand water back.
System wet_box(const Comm& comm, std::size_t grains, const std::string& normal, const std::string& cohesion) {
  const double L = 0.02;
  test::SystemBuilder b({test::glass(), test::steel()}, normal, "spring", cohesion);
  b.all_pairs([](PairProperties& p) {
    p.friction = 0.3;
    p.bridge_volume = 5e-11;
    p.bridge_water_from_grains = true;
    p.cohesion_force = 5e-4;
    p.cohesion_distance = 3e-4;
  });
  const auto spheres = generate_spheres(BoxRegion{{0, 0, 0}, {L, L, 1.5 * L}}, {0.8e-3, 1.2e-3}, grains, 7, 1000, "test");
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const double s = (k % 2 == 0) ? 1.0 : -1.0;
    b.grain(0, spheres[k].radius, spheres[k].position, {0.4 * s, -0.3 * s, -0.2});
  }
  b.wall("floor", Plane{{0, 0, 0}, {0, 0, 1}}, 1).wall("x0", Plane{{0, 0, 0}, {1, 0, 0}}, 1);
  b.wall("x1", Plane{{L, 0, 0}, {-1, 0, 0}}, 1).wall("y0", Plane{{0, 0, 0}, {0, 1, 0}}, 1);
  b.wall("y1", Plane{{0, L, 0}, {0, -1, 0}}, 1);
  System sys = b.build();
  // The floor slides: its work on the grains is summed over the ranks a step late (DeferredWallSum).
  sys.walls.front().motion = VelocityProfile::constant({0.05, 0.0, 0.0});
  sys.domain_lo = {-1e-3, -1e-3, -1e-3};
  sys.domain_hi = {L + 1e-3, L + 1e-3, 1.5 * L + 1e-3};
  for (auto& w : sys.particles.water) w = 2e-11;
  sys.gravity = {0, 0, -9.81};
  sys.dt = normal == "hertz" ? 2e-7 : 5e-7;
  sys.comm = comm;
  return sys;
}

// Dry grains of a 1:10 grading by mass thrown about in a box, settling.
System graded_box(const Comm& c) {
  const double L = 0.02;
  test::SystemBuilder b({test::glass()}, "linear", "spring", "none");
  b.all_pairs([](PairProperties& p) { p.friction = 0.3; });
  const SizeDistribution sizes{0.4e-3, 4e-3, SizeDistribution::Weighting::mass};
  const auto spheres = generate_spheres(BoxRegion{{0, 0, 0}, {L, L, 0.4 * L}}, sizes, 1500, 3, 1000, "test");
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const double s = (k % 2 == 0) ? 1.0 : -1.0;
    b.grain(0, spheres[k].radius, spheres[k].position, {0.3 * s, 0.2 * s, -0.1});
  }
  b.cube_walls(L, 0);
  System sys = b.build();
  sys.gravity = {0, 0, -9.81};
  sys.dt = 0.3 * time_step_report(sys).stable_limit;
  sys.comm = c;
  return sys;
}

TEST(RankDeterminism, WetGrainsMigratingAcrossRanksGiveTheBitsOfOneRank) {
  const Comm world = Comm::world();
  // The gas drifting towards the wall x0 (and gravity tilted that way): the grains crowd one side,
  // so that however the first partition splits the box (side by side, as it should for grains
  // settling straight down), the work moves between the ranks. A tight threshold and coarse
  // blocks: the blocks are repartitioned on the way.
  auto tilted = [](System sys) {
    sys.gravity = {-6.0, 0.0, -7.0};
    for (auto& v : sys.particles.velocity) v.x -= 1.0;
    return sys;
  };
  const Outcome one = run(tilted(wet_box(Comm::self(), 1200, "linear", "capillary")), 8000);
  const Outcome many = run(tilted(wet_box(world, 1200, "linear", "capillary")), 8000, work_balance(1.03, 3));
  expect_same_as_one_rank(one, many, world);
  EXPECT_GT(one.water.bridges, 50) << "bridges must exist for the test to mean anything";
  if (world.size() > 1) {
    EXPECT_GT(many.halo.migrated, 0) << "grains must change rank during the run";
    EXPECT_GT(many.halo.ghost_fraction, 0.0);
    EXPECT_GT(many.halo.repartitions, 1) << "the run must repartition after the first partition";
    EXPECT_LT(many.halo.imbalance, 1.5);
    if (world.root()) std::printf("[halo] repartitions %lld, imbalance %.3f, ghost fraction %.3f, migrated %lld\n", static_cast<long long>(many.halo.repartitions), many.halo.imbalance, many.halo.ghost_fraction, static_cast<long long>(many.halo.migrated));
  }
}

TEST(RankDeterminism, HertzWithLinearCohesionGivesTheBitsOfOneRank) {
  const Comm world = Comm::world();
  const Outcome one = run(wet_box(Comm::self(), 800, "hertz", "linear"), 1200);
  const Outcome many = run(wet_box(world, 800, "hertz", "linear"), 1200);
  expect_same_as_one_rank(one, many, world);
}

// Repartitions by the ranks' speeds come at any step (when the host slows a core): one in place,
// with lopsided shares, then another with the shares the other way round, in the middle of a dry
// run (the near list and the batched kernel) and of a wet one (bridges and their water). The lists
// are rebuilt where the grains were at the last rebuild: the bits of one rank.
TEST(RankDeterminism, RepartitioningInPlaceMidRunGivesTheBitsOfOneRank) {
  const Comm world = Comm::world();
  std::vector<double> up, down;
  for (int r = 0; r < world.size(); ++r) up.push_back(1.0 + r), down.push_back(static_cast<double>(world.size() - r));
  for (const bool wet : {false, true}) {
    SCOPED_TRACE(wet ? "wet" : "dry");
    auto box = [wet](const Comm& c) { return wet ? wet_box(c, 800, "linear", "capillary") : graded_box(c); };
    const int steps = 3000;
    const std::vector<Repartition> moves{{steps / 3, up}, {2 * steps / 3 + 1, down}};
    const Outcome one = run(box(Comm::self()), steps);
    const Outcome many = run(box(world), steps, work_balance(), moves);
    expect_same_as_one_rank(one, many, world, false);
    EXPECT_GT(one.history.size(), 100u) << "contacts must form for the test to mean anything";
    if (wet) {
      EXPECT_GT(one.water.bridges, 20) << "and bridges";
    }
    if (world.size() > 1) {
      EXPECT_EQ(many.halo.speed_repartitions, 2);
      EXPECT_GT(many.halo.migrated, 0) << "the repartitions must move grains";
    }
  }
}

// A 1:10 grading by mass (mostly small grains, a few large ones searching five cells to each side,
// neighbor/search_range.hpp) thrown across the partition and settling: the deeper ghost layer of
// the large grains and their pair rows by id give the bits of one rank.
TEST(RankDeterminism, AOneToTenGradingGivesTheBitsOfOneRank) {
  const Comm world = Comm::world();
  const Outcome one = run(graded_box(Comm::self()), 6000);
  const Outcome many = run(graded_box(world), 6000);
  expect_same_as_one_rank(one, many, world);
  EXPECT_GT(one.history.size(), 200u) << "contacts must form for the test to mean anything";
}

// Three grains on four ranks: at least one rank owns nothing, and still takes part.
TEST(RankDeterminism, RanksWithoutParticlesTakePart) {
  const Comm world = Comm::world();
  auto box = [](const Comm& c) {
    test::SystemBuilder b({test::glass()}, "linear", "spring", "none");
    b.grain(0, 1e-3, {0.002, 0.002, 0.004}, {0.1, 0, 0}).grain(0, 1e-3, {0.0042, 0.002, 0.004}).grain(0, 1e-3, {0.015, 0.015, 0.002});
    b.cube_walls(0.02, 0);
    System s = b.build();
    s.gravity = {0, 0, -9.81};
    s.comm = c;
    return s;
  };
  const Outcome one = run(box(Comm::self()), 3000);
  const Outcome many = run(box(world), 3000);
  expect_same_as_one_rank(one, many, world);
  EXPECT_EQ(many.total, 3);
}

// Every grain starts exactly on a cell face in x, in planes of grains 10 µm apart, so that many sit
// on the faces between the blocks of cells the ranks own and touch across them as they move: no
// NaN, no grain lost or doubled, the bits of one rank.
TEST(RankDeterminism, GrainsExactlyOnCellAndRankBoundariesGiveTheBitsOfOneRank) {
  const Comm world = Comm::world();
  auto box = [](const Comm& c) {
    const double L = 0.02, r = 0.9e-3, a = 2 * r + 1e-5;
    test::SystemBuilder b({test::glass()}, "linear", "spring", "none");
    b.cube_walls(L, 0);
    System probe = b.build();
    probe.particles.add(0, 0, r, 2546, {0.5 * L, 0.5 * L, 0.5 * L});
    const NeighborSearch nb(probe, 4e-5);
    const Vec3 h = nb.grid().cell_size(), o = nb.grid().origin();
    for (int i = 1; o.x + i * h.x < L - r; ++i)
      for (int j = 0; (j + 1) * a < L; ++j)
        for (int k = 0; (k + 1) * a < L; ++k)
          if (o.x + i * h.x > r)
            b.grain(0, r, {o.x + i * h.x, r + 5e-6 + j * a, r + 5e-6 + k * a},
                    (i % 2 == 0 ? 1.0 : -1.0) * Vec3{0.3, 0.05 * ((j + k) % 3 - 1), 0.0});
    System s = b.build();
    s.gravity = {0, 0, -9.81};
    s.comm = c;
    return s;
  };
  const Outcome one = run(box(Comm::self()), 500);
  const Outcome many = run(box(world), 500);
  expect_same_as_one_rank(one, many, world);
  EXPECT_GT(many.total, 100);
  EXPECT_GT(one.history.size(), 100u) << "contacts must form for the test to mean anything";
  for (const auto& [id, g] : many.grains) {
    ASSERT_TRUE(std::isfinite(g.x.x) && std::isfinite(g.x.y) && std::isfinite(g.x.z)) << "grain " << id;
    ASSERT_TRUE(std::isfinite(g.f.x) && std::isfinite(g.f.y) && std::isfinite(g.f.z)) << "grain " << id;
  }
}

}  // namespace
}  // namespace sable
