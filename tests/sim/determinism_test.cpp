// The same scene gives the same bits at any OMP_NUM_THREADS: every particle's position,
// velocity, spin and every contact history after many steps, through neighbor rebuilds, with
// tangential springs and capillary bridges forming and breaking.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <vector>

#include "sable/scene/particle_generation.hpp"
#include "sable/sim/measure.hpp"
#include "support/same_bits.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

using test::same_bits;

struct State {
  std::vector<std::int64_t> id;
  std::vector<Vec3> x, v, w, f;
  std::vector<double> history;
  std::vector<Vec3> wall_force;
  double energy_balance = 0.0;
};

// A box of 3000 grains (above the threshold where loops are threaded), or a flat layer of 3000
// smaller ones over 60 × 60 mm: the layer gets longer traversal blocks, one across its height,
// so half the colors are empty (sim/neighbor_search.cpp, traversal_block_edges).
// How the steps are run: one step() call each, or one advance() call for all, with the plain steps'
// threads on a team (core/thread_team.hpp) or in a region a pass.
enum class Stepping { one_at_a_time, one_call_team, one_call_regions };

State run(int threads, const std::string& normal, const std::string& tangential, const std::string& cohesion,
          bool flat = false, Stepping stepping = Stepping::one_at_a_time) {
  omp_set_num_threads(threads);
  const double L = flat ? 0.06 : 0.03;
  const double H = flat ? 0.005 : 2 * L;
  test::SystemBuilder b({test::glass(), test::steel()}, normal, tangential, cohesion);
  b.all_pairs([](PairProperties& p) {
    p.friction = 0.3;
    p.bridge_volume = 2.8e-10;
    p.cohesion_force = 5e-4;
    p.cohesion_distance = 3e-4;
  });
  const auto spheres = flat ? generate_spheres(BoxRegion{{0, 0, 0}, {L, L, H}}, {1.0e-3, 1.2e-3}, 3000, 42, 1000, "test")
                            : generate_spheres(BoxRegion{{0, 0, 0}, {L, L, H}}, {1.0e-3, 2.0e-3}, 3000, 42, 1000, "test");
  for (const auto& s : spheres) b.grain(0, s.radius, s.position, {0.1, -0.2, -0.1});
  b.wall("floor", Plane{{0, 0, 0}, {0, 0, 1}}, 1).wall("x0", Plane{{0, 0, 0}, {1, 0, 0}}, 1);
  b.wall("x1", Plane{{L, 0, 0}, {-1, 0, 0}}, 1).wall("y0", Plane{{0, 0, 0}, {0, 1, 0}}, 1);
  b.wall("y1", Plane{{0, L, 0}, {0, -1, 0}}, 1);
  System sys = b.build();
  sys.gravity = {0, 0, -9.81};
  sys.domain_lo = {-1e-3, -1e-3, -1e-3};
  sys.domain_hi = {L + 1e-3, L + 1e-3, H + 1e-3};
  sys.dt = normal == "hertz" ? 4e-7 : 1e-6;
  ParallelSettings par;
  par.thread_team = stepping != Stepping::one_call_regions;
  Simulation sim(std::move(sys), 5e-5, Distribution::replicated, par);  // a thin skin: many rebuilds
  sim.setup();
  if (stepping == Stepping::one_at_a_time) {
    for (int s = 0; s < 2500; ++s) sim.step();
  } else {
    EXPECT_EQ(sim.advance(2500), 2500);
  }
  EXPECT_GE(sim.neighbors().rebuild_count(), 5);
  if (flat) {  // one block across the height (the odd-z colors empty), longer ones along the layer
    const auto& nb = sim.neighbors();
    for (int color = 4; color < kColors; ++color) EXPECT_TRUE(nb.bins().blocks_of_color[static_cast<std::size_t>(color)].empty());
    EXPECT_GT(nb.grid().block_edges()[0] * nb.grid().block_edges()[1], 4);
  }
  State st;
  const auto& p = sim.system().particles;
  st.id = p.id;
  st.x = p.position;
  st.v = p.velocity;
  st.w = p.angular_velocity;
  st.f = p.force;
  st.history = sim.neighbors().pairs().history;
  for (const auto& w : sim.system().walls) st.wall_force.push_back(w.force);
  st.energy_balance = measure(sim.system(), sim.neighbors()).energy.balance();
  return st;
}

struct Combo {
  const char* normal;
  const char* tangential;
  const char* cohesion;
  bool flat = false;
};

class Determinism : public ::testing::TestWithParam<Combo> {};

void expect_same_motion(const State& a, const State& b) {
  EXPECT_TRUE(same_bits(a.id, b.id));
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.v, b.v));
  EXPECT_TRUE(same_bits(a.w, b.w));
  EXPECT_TRUE(same_bits(a.f, b.f));
  EXPECT_TRUE(same_bits(a.history, b.history));
  EXPECT_TRUE(same_bits(a.wall_force, b.wall_force));
}

TEST_P(Determinism, OneAndTwoThreadsGiveIdenticalBits) {
  const Combo c = GetParam();
  const State a = run(1, c.normal, c.tangential, c.cohesion, c.flat);
  const State b = run(2, c.normal, c.tangential, c.cohesion, c.flat);
  expect_same_motion(a, b);
  EXPECT_EQ(std::memcmp(&a.energy_balance, &b.energy_balance, sizeof(double)), 0);
}

// advance() keeps the threads of the steps between rebuilds on one team and runs each rebuilding
// step's rebuild outside it: the bits of one thread stepping one step at a time, and of a region
// a pass.
TEST_P(Determinism, TwoThreadsInOneCallOnATeamOrARegionAPassGiveTheBitsOfOne) {
  const Combo c = GetParam();
  const State a = run(1, c.normal, c.tangential, c.cohesion, c.flat);
  for (Stepping s : {Stepping::one_call_team, Stepping::one_call_regions}) {
    expect_same_motion(a, run(2, c.normal, c.tangential, c.cohesion, c.flat, s));
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, Determinism,
                         ::testing::Values(Combo{"linear", "regularized", "none"}, Combo{"hertz", "spring", "none"},
                                           Combo{"hertz", "spring", "capillary"},
                                           Combo{"linear", "spring", "linear"},
                                           Combo{"hertz", "spring", "none", true},
                                           Combo{"linear", "regularized", "capillary", true}),
                         [](const auto& info) {
                           return std::string(info.param.normal) + "_" + info.param.tangential + "_" +
                                  info.param.cohesion + (info.param.flat ? "_flat_layer" : "");
                         });

}  // namespace
}  // namespace sable
