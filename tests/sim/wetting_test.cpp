#include "sable/sim/wetting.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sable/core/random.hpp"
#include "support/record.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

test::SystemBuilder wet_builder() {
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", "none", "capillary");
  b.all_pairs([](PairProperties& p) {
    p.restitution = 0.9;
    p.normal_stiffness = 1e6;
    p.bridge_volume = 1e-9;  // the largest bridge
    p.bridge_water_from_grains = true;
  });
  return b;
}

// Two grains meet: the bridge takes all the water they offer (one contact each); pulled apart
// beyond the rupture distance it breaks and gives half back to each.
TEST(Water, BridgeTakesTheGrainsWaterAndGivesItBackWhenItBreaks) {
  test::SystemBuilder b = wet_builder();
  const double r = 1.5e-3;
  b.grain(0, r, {-r - 1e-6, 0, 0}, {0.01, 0, 0}).grain(0, r, {r + 1e-6, 0, 0}, {-0.01, 0, 0});
  System sys = b.build();
  sys.particles.water[0] = 1e-10;
  sys.particles.water[1] = 3e-10;
  Simulation sim(std::move(sys), 1e-3);
  sim.setup();
  for (int s = 0; s < 400 && water_budget(sim.system(), sim.neighbors()).bridges == 0; ++s) sim.step();
  WaterBudget w = water_budget(sim.system(), sim.neighbors());
  ASSERT_EQ(w.bridges, 1);
  EXPECT_DOUBLE_EQ(w.in_bridges, 4e-10);
  EXPECT_EQ(w.on_grains, 0.0);
  // Pull them apart well beyond D_rupt = V^(1/3) = 0.74 mm.
  for (std::size_t i = 0; i < 2; ++i) sim.system().particles.velocity[i] = {sim.system().particles.position[i].x > 0 ? 1.0 : -1.0, 0, 0};
  for (int s = 0; s < 1000; ++s) sim.step();
  w = water_budget(sim.system(), sim.neighbors());
  EXPECT_EQ(w.bridges, 0);
  EXPECT_DOUBLE_EQ(sim.system().particles.water[0], 2e-10);
  EXPECT_DOUBLE_EQ(sim.system().particles.water[1], 2e-10);
}

// A wet, agitated gas: bridges form at contacts and break beyond their rupture distance many
// times; the water in bridges plus on grains stays the total to round-off.
TEST(Water, ManyFormationsAndRupturesConserveTheTotalToRoundOff) {
  test::SystemBuilder b = wet_builder();
  const double r = 1.5e-3, L = 0.02;
  RandomStream rng(3);
  b.lattice_gas(0, r, L, {6, 6, 6}, {6.2, 6.2, 6.2}, 0.3, rng);
  b.cube_walls(L, 1);
  System sys = b.build();
  for (std::size_t i = 0; i < sys.particles.size(); ++i) sys.particles.water[i] = 1e-10;
  Simulation sim(std::move(sys), 3e-4);
  sim.setup();
  const double total = water_budget(sim.system(), sim.neighbors()).total();
  std::int64_t last = 0, changes = 0;
  double worst = 0.0;
  for (int s = 1; s <= 20000; ++s) {
    sim.step();
    if (s % 100 == 0) {
      const WaterBudget w = water_budget(sim.system(), sim.neighbors());
      changes += std::abs(w.bridges - last);
      last = w.bridges;
      worst = std::max(worst, std::abs(w.total() - total) / total);
    }
  }
  test::record("largest relative change of the total water", worst, 0.0, "-");
  EXPECT_GT(changes, 50);  // bridges did form and break, many times
  EXPECT_LT(worst, 1e-13);
}

TEST(Water, WettingPutsTheSameVolumeAtEveryContact) {
  test::SystemBuilder b = wet_builder();
  const double r = 1.5e-3;
  b.grain(0, r, {0, 0, 0}).grain(0, r, {2 * r - 1e-6, 0, 0}).grain(0, r, {0, 2 * r - 1e-6, 0}).grain(0, r, {0.01, 0.01, 0});
  System sys = b.build();
  Simulation sim(std::move(sys), 1e-4);
  sim.setup();
  EXPECT_EQ(wet_contacts(sim.system(), sim.neighbors(), 6e-10, "test"), 2);
  const WaterBudget w = water_budget(sim.system(), sim.neighbors());
  EXPECT_EQ(w.bridges, 2);
  EXPECT_DOUBLE_EQ(w.in_bridges, 6e-10);
  EXPECT_THROW(wet_contacts(sim.system(), sim.neighbors(), 1e-8, "test"), InputError);  // 5e-9 per bridge > 1e-9
}

}  // namespace
}  // namespace sable
