// Ghost exchange and migration on hand-built configurations, on however many ranks ctest gives:
// after a rebuild every grain is owned by exactly one rank, the owner of its cell; a rank's ghosts
// are grains next to its cells, with their owners' bits; a grain that
// crosses into another rank's blocks moves there with its tangential spring and its water.
#include <gtest/gtest.h>

#include <cstring>
#include <map>

#include "sable/parallel/mpi_comm.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

// A row of grains along x through the whole domain, touching pairwise (so contacts cross every
// rank boundary), wet, with tangential springs: friction and a sideways push.
System row(const Comm& comm, int grains) {
  test::SystemBuilder b({test::glass()}, "linear", "spring", "capillary");
  b.all_pairs([](PairProperties& p) {
    p.bridge_volume = 1e-11;
    p.bridge_water_from_grains = true;
  });
  const double r = 1e-3;
  for (int k = 0; k < grains; ++k)
    b.grain(0, r, {r + k * 1.999 * r, 0.01, 0.01}, {0.0, k % 2 == 0 ? 0.01 : -0.01, 0.0});
  System sys = b.build();
  for (auto& w : sys.particles.water) w = 1e-11;
  sys.domain_lo = {0, 0, 0};
  sys.domain_hi = {2.0 * r * grains + 1e-3, 0.02, 0.02};
  sys.comm = comm;
  return sys;
}

TEST(Halo, EveryGrainHasOneOwnerAndGhostsAreBitwiseCopies) {
  const Comm world = Comm::world();
  Simulation sim(row(world, 60), 1e-4);
  sim.setup();
  const auto& p = sim.system().particles;
  const auto& grid = sim.neighbors().grid();
  const auto& d = sim.halo().decomposition();
  // Owned grains are in cells of this rank's blocks.
  for (std::size_t i = 0; i < p.owned(); ++i) EXPECT_EQ(d.owner_of_cell(grid.index(p.position[i])), world.rank());
  EXPECT_EQ(world.sum(static_cast<std::int64_t>(p.owned())), 60);
  // Ghosts: other ranks' grains, each in or next to a cell of this rank's blocks.
  for (std::size_t g = p.owned(); g < p.size(); ++g) {
    EXPECT_NE(d.owner_of_cell(grid.index(p.position[g])), world.rank());
    const auto c = grid.coords(p.position[g]);
    bool near = false;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (grid.contains(c[0] + dx, c[1] + dy, c[2] + dz) &&
              d.owner_of_cell(grid.index(c[0] + dx, c[1] + dy, c[2] + dz)) == world.rank())
            near = true;
    EXPECT_TRUE(near) << "ghost " << p.id[g] << " is not next to a cell of this rank";
  }
  // A ghost's position equals its owner's: sum of positions of owned grains by id, against ghosts.
  for (int step = 0; step < 20; ++step) sim.step();
  sim.sync_ghosts();
  std::vector<double> owned_x(60, 0.0), ghost_x(60, 0.0), ghost_seen(60, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto id = static_cast<std::size_t>(p.id[i]);
    if (p.is_owned(i)) owned_x[id] = p.position[i].y;
  }
  MPI_Allreduce(MPI_IN_PLACE, owned_x.data(), 60, MPI_DOUBLE, MPI_SUM, mpi_comm(world));
  std::int64_t mismatched = 0;
  for (std::size_t g = p.owned(); g < p.size(); ++g)
    if (std::memcmp(&p.position[g].y, &owned_x[static_cast<std::size_t>(p.id[g])], sizeof(double)) != 0) ++mismatched;
  EXPECT_EQ(world.sum(mismatched), 0);
  if (world.size() > 1) {
    EXPECT_GT(world.sum(static_cast<std::int64_t>(p.ghosts())), 0);
  }
}

TEST(Halo, GhostsInARunOfSlotsAreUpdatedInPlaceWithTheOwnersBits) {
  // Along a row each rank's ghosts from one side are a run of cells, sent in their cell order: the
  // every-step update lands straight in their slots, and the ghosts still carry their owners' bits,
  // whether the update goes through the node's shared memory (all these ranks share one node) or
  // by MPI messages.
  const Comm world = Comm::world();
  for (const bool channels : {true, false}) {
    ParallelSettings par;
    par.node_channels = channels;
    Simulation sim(row(world, 60), 1e-4, Distribution::replicated, par);
    sim.setup();
    if (world.size() > 1) {
      EXPECT_EQ(sim.halo().stats().in_place_fraction, 1.0);
      EXPECT_EQ(sim.halo().stats().channel_fraction, channels ? 1.0 : 0.0);
    }
    for (int step = 0; step < 30; ++step) sim.step();
    sim.sync_ghosts();
    const auto& p = sim.system().particles;
    std::vector<double> owned(3 * 60, 0.0);
    for (std::size_t i = 0; i < p.owned(); ++i) {
      const auto k = 3 * static_cast<std::size_t>(p.id[i]);
      owned[k] = p.position[i].x, owned[k + 1] = p.velocity[i].y, owned[k + 2] = p.angular_velocity[i].z;
    }
    MPI_Allreduce(MPI_IN_PLACE, owned.data(), 3 * 60, MPI_DOUBLE, MPI_SUM, mpi_comm(world));
    std::int64_t mismatched = 0;
    for (std::size_t g = p.owned(); g < p.size(); ++g) {
      const auto k = 3 * static_cast<std::size_t>(p.id[g]);
      const double mine[3] = {p.position[g].x, p.velocity[g].y, p.angular_velocity[g].z};
      if (std::memcmp(mine, &owned[k], sizeof(mine)) != 0) ++mismatched;
    }
    EXPECT_EQ(world.sum(mismatched), 0) << (channels ? "through node channels" : "by MPI messages");
  }
}

TEST(Halo, AGrainMovingToAnotherRankTakesItsSpringAndWaterWithIt) {
  const Comm world = Comm::world();
  // Two touching grains held together by a bridge and sheared sideways, driven along +x through
  // the domain: they cross every rank boundary. The spring and the bridge must survive each move.
  test::SystemBuilder b({test::glass()}, "linear", "spring", "capillary");
  b.all_pairs([](PairProperties& p) {
    p.bridge_volume = 1e-11;
    p.bridge_water_from_grains = true;
    p.friction = 0.5;
  });
  b.grain(0, 1e-3, {0.002, 0.01, 0.01}, {2.0, 0.02, 0.0}).grain(0, 1e-3, {0.002 + 1.998e-3, 0.01, 0.01}, {2.0, -0.02, 0.0});
  System sys = b.build();
  for (auto& w : sys.particles.water) w = 1e-11;
  sys.domain_lo = {0, 0, 0};
  sys.domain_hi = {0.05, 0.02, 0.02};
  System alone = sys;
  alone.comm = Comm::self();
  sys.comm = world;
  Simulation ref(std::move(alone), 1e-4);
  Simulation sim(std::move(sys), 1e-4);
  ref.setup();
  sim.setup();
  for (int s = 0; s < 18000; ++s) {
    ref.step();
    sim.step();
  }
  // Both grains travelled 36 mm: through every rank's blocks.
  const auto& p = sim.system().particles;
  std::int64_t bad = 0;
  for (std::size_t i = 0; i < p.owned(); ++i) {
    const std::size_t k = test::index_of(ref.system(), p.id[i]);
    if (std::memcmp(&p.position[i], &ref.system().particles.position[k], sizeof(Vec3)) != 0) ++bad;
    if (std::memcmp(&p.water[i], &ref.system().particles.water[k], sizeof(double)) != 0) ++bad;
    if (std::memcmp(&p.angular_velocity[i], &ref.system().particles.angular_velocity[k], sizeof(Vec3)) != 0) ++bad;
  }
  EXPECT_EQ(world.sum(bad), 0);
  EXPECT_GT(ref.system().particles.position[0].x, 0.03);
  if (world.size() > 1) {
    EXPECT_GE(sim.halo().stats().migrated, 2);
  }
}

}  // namespace
}  // namespace sable
