// The batched kernels (sim/dry_pair_batch.hpp for grain pairs, sim/wall_batch.hpp for grain–wall
// contacts) and the one-at-a-time loops evaluate the same contacts into the same bits: forces,
// torques, energies, contact counts, deepest overlaps, every contact history and the walls'
// resultants, for each normal × tangential law, with one material (batches read the laws'
// parameters once) and with two mixed (each lane looks its pair up; a wall batch is cut where the
// material pair changes); under a cohesion law the pairs go one at a time either way and the wall
// contacts are batched or not (walls never cohere, so wet scenes batch them too).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "sable/sim/forces.hpp"
#include "support/same_bits.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

using test::same_bits;

struct Case {
  const char* normal;
  const char* tangential;
  bool two_materials;
  const char* cohesion = "none";
};

// A lattice of slightly overlapping grains of scattered sizes, thrown into motion and spin and
// stepped: many contacts, sliding ones, fresh ones and ones opening, histories of every age.
Simulation jostled_lattice(const Case& c) {
  const int n = 12;
  const double spacing = 1.99e-3, L = n * spacing;
  test::SystemBuilder b({test::glass(), test::steel()}, c.normal, c.tangential, c.cohesion);
  b.all_pairs([](PairProperties& p) {
    p.friction = 0.4;
    p.tangential_viscosity = 50.0;
    p.cohesion_force = 1e-3;
    p.cohesion_distance = 5e-5;
  });
  std::uint64_t seed = 12345;
  auto uniform = [&seed] {  // in [-1, 1), a fixed sequence
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) * 0x1p-52 - 1.0;
  };
  int k = 0;
  for (int ix = 0; ix < n; ++ix)
    for (int iy = 0; iy < n; ++iy)
      for (int iz = 0; iz < 10; ++iz, ++k) {
        const Vec3 x{(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing};
        b.grain(c.two_materials ? k % 2 : 0, 1e-3 * (1.0 + 0.02 * uniform()), x,
                {0.05 * uniform(), 0.05 * uniform(), 0.05 * uniform()}, {50 * uniform(), 50 * uniform(), 50 * uniform()});
      }
  b.cube_walls(L, 1);
  System sys = b.build();
  sys.dt = 1e-7;
  Simulation sim(std::move(sys), 2e-4);
  sim.setup();
  for (int s = 0; s < 300; ++s) sim.step();
  return sim;
}

struct Evaluation {
  ParticleStore p;
  std::vector<double> pair_history, wall_history;
  std::vector<Vec3> wall_force, wall_torque;
  DeepestOverlap deepest;
};

Evaluation evaluate(const Simulation& sim, PairKernel kernel) {
  System sys = sim.system();
  NeighborSearch nb = sim.neighbors();
  compute_contact_forces(sys, nb, kernel);
  Evaluation e{sys.particles, nb.pairs().history, nb.walls().history, {}, {}, sys.deepest_overlap};
  for (const auto& w : sys.walls) {
    e.wall_force.push_back(w.force);
    e.wall_torque.push_back(w.torque);
  }
  return e;
}

class ContactKernels : public ::testing::TestWithParam<Case> {};

TEST_P(ContactKernels, BatchedAndOneAtATimeGiveTheSameBits) {
  const Simulation sim = jostled_lattice(GetParam());
  int touching = 0;
  for (const auto n : sim.system().particles.contact_count) touching += n;
  ASSERT_GT(touching, 2000);  // the packing is in contact: the comparison means something
  const Evaluation a = evaluate(sim, PairKernel::batched);
  const Evaluation b = evaluate(sim, PairKernel::one_pair_at_a_time);
  // What a force evaluation writes to the grains, the contacts and the walls.
  EXPECT_TRUE(same_bits(a.p.force, b.p.force));
  EXPECT_TRUE(same_bits(a.p.torque, b.p.torque));
  EXPECT_TRUE(same_bits(a.p.dissipated_damping, b.p.dissipated_damping));
  EXPECT_TRUE(same_bits(a.p.work_tangential, b.p.work_tangential));
  EXPECT_TRUE(same_bits(a.p.contact_count_next, b.p.contact_count_next));
  EXPECT_EQ(std::memcmp(&a.deepest.ratio, &b.deepest.ratio, sizeof(double)), 0);
  EXPECT_EQ(a.deepest.id, b.deepest.id);
  EXPECT_GT(a.deepest.ratio, 0.0);
  EXPECT_TRUE(same_bits(a.pair_history, b.pair_history));
  EXPECT_TRUE(same_bits(a.wall_history, b.wall_history));
  EXPECT_TRUE(same_bits(a.wall_force, b.wall_force));
  EXPECT_TRUE(same_bits(a.wall_torque, b.wall_torque));
  // And the evaluation did something: forces differ from gravity alone, the lattice presses on
  // the floor and the four sides.
  const ParticleStore gravity_only = [&] {
    System sys = sim.system();
    clear_and_apply_gravity(sys);
    return sys.particles;
  }();
  EXPECT_FALSE(same_bits(a.p.force, gravity_only.force));
  int pushed = 0;
  for (const Vec3& f : a.wall_force) pushed += norm(f) > 0.0 ? 1 : 0;
  EXPECT_GE(pushed, 5);
}

INSTANTIATE_TEST_SUITE_P(Laws, ContactKernels,
                         ::testing::Values(Case{"hertz", "spring", false}, Case{"hertz", "spring", true},
                                           Case{"linear", "regularized", false}, Case{"linear", "regularized", true},
                                           Case{"linear", "spring", true}, Case{"hertz", "none", false},
                                           Case{"linear", "regularized", false, "constant"},
                                           Case{"hertz", "spring", true, "linear"}),
                         [](const auto& info) {
                           return std::string(info.param.normal) + "_" + info.param.tangential +
                                  (info.param.two_materials ? "_two_materials" : "_one_material") + "_" +
                                  info.param.cohesion;
                         });

}  // namespace
}  // namespace sable
