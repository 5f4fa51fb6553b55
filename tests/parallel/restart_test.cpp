// A run continued from a snapshot gives the bits of the run that never stopped, also when the
// snapshot was written on one rank and the run continues on all of them (ctest runs this over
// ranks × threads): grains, walls under load control, tangential springs and liquid bridges.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

#include <unistd.h>

#include "sable/io/checkpoint.hpp"
#include "sable/io/snapshot.hpp"
#include "sable/scene/particle_generation.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

System pressed_box(const Comm& comm) {
  const double L = 0.015;
  test::SystemBuilder b({test::glass()}, "hertz", "spring", "capillary");
  b.all_pairs([](PairProperties& p) {
    p.friction = 0.4;
    p.bridge_volume = 4e-11;
    p.bridge_water_from_grains = true;
  });
  // A dense lattice of slightly overlapping grains with scattered velocities: every grain has
  // several contacts (so the order of its forces matters) and many cross cell boundaries between
  // rebuilds (so a restart that re-binned them where they are now would change that order).
  const double a = 0.98e-3;
  std::int64_t k = 0;
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 12; ++y)
      for (int x = 0; x < 12; ++x, ++k) {
        const double s = std::sin(1.7 * static_cast<double>(k)), c = std::cos(2.3 * static_cast<double>(k));
        b.grain(0, 0.5e-3 * (1.0 + 0.02 * s), {1.2e-3 + a * x, 1.2e-3 + a * y, 0.6e-3 + a * z}, {0.5 * s, 0.5 * c, 0.3 * s * c});
      }
  b.cube_walls(L, 0);
  System sys = b.build();
  for (auto& w : sys.particles.water) w = 3e-11;
  // The lid (z1) under load control: its velocity is state the restart must carry.
  sys.walls.back().motion = LoadControl{{0, 0, -1}, 1.0, 0.01, 0.5};
  sys.gravity = {0, 0, -9.81};
  sys.dt = 2e-7;
  sys.comm = comm;
  return sys;
}

using Grains = std::map<std::int64_t, std::array<Vec3, 4>>;

Grains grains_of(const Simulation& sim) {
  Grains g;
  const auto& p = sim.system().particles;
  for (std::size_t i = 0; i < p.owned(); ++i) g[p.id[i]] = {p.position[i], p.velocity[i], p.angular_velocity[i], p.force[i]};
  return g;
}

TEST(Restart, ContinuingFromAOneRankSnapshotOnAllRanksGivesTheUninterruptedBits) {
  const Comm world = Comm::world();
  const int first = 1537, second = 1500;  // the snapshot falls between two rebuilds
  // Every rank runs the reference alone, and writes the snapshot of its half-way point.
  Simulation ref(pressed_box(Comm::self()), 2e-4);
  ref.setup();
  for (int s = 0; s < first; ++s) ref.step();
  const auto dir = std::filesystem::temp_directory_path() / ("sable-restart-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string mine = (dir / ("half-" + std::to_string(world.rank()) + ".h5")).string();
  write_snapshot(mine, ref.system(), ref.neighbors(), "scene text", {0, first, 0.0, {}});
  for (int s = 0; s < second; ++s) ref.step();
  world.barrier();

  // All ranks continue from rank 0's snapshot.
  std::string shared = mine;
  world.broadcast(shared, 0);
  Checkpoint cp = read_checkpoint(shared, world);
  EXPECT_EQ(cp.step, first);
  System sys = pressed_box(world);
  restore_checkpoint(cp, sys);
  Simulation sim(std::move(sys), 2e-4, Distribution::partitioned);
  sim.resume(std::move(cp.history));
  for (int s = 0; s < second; ++s) sim.step();

  const Grains want = grains_of(ref), got = grains_of(sim);
  std::int64_t bad = 0;
  for (const auto& [id, g] : got) {
    const auto it = want.find(id);
    if (it == want.end() || std::memcmp(g.data(), it->second.data(), sizeof(g)) != 0) ++bad;
  }
  EXPECT_EQ(world.sum(bad), 0);
  EXPECT_EQ(world.sum(static_cast<std::int64_t>(got.size())), static_cast<std::int64_t>(want.size()));
  const Wall& lid_ref = ref.system().walls.back();
  const Wall& lid = sim.system().walls.back();
  EXPECT_EQ(std::memcmp(&lid.displacement, &lid_ref.displacement, sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(&lid.force, &lid_ref.force, sizeof(Vec3)), 0);
  EXPECT_NE(lid.velocity.z, 0.0) << "the lid must be moving for the test to mean anything";
  world.barrier();
  std::filesystem::remove(mine);
  world.barrier();
  std::filesystem::remove_all(dir);  // each rank's own (named by its process id)
}

}  // namespace
}  // namespace sable
