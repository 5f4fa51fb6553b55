// Simulation::advance(n) runs n steps with each step's last half kick folded into the next step's
// first pass over the grains, and, when no wall is under load control, the walls' resultants
// summed in the next step's verdict: the state after it must have the bits of n calls to step(),
// for any thread count, with a load-controlled lid (kicked by the walls' own pass) or one driven
// at a prescribed velocity, and a moving floor.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <tuple>
#include <vector>

#include "support/same_bits.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

using test::same_bits;

// 2548 grains (the per-grain loops are threaded) on a cubic lattice, each overlapping its
// neighbours by 2 µm and moving at up to 0.03 m/s, on a floor that slides along x, under a lid
// that falls onto them and presses with 2 N (load control), or that comes down at 0.01 m/s.
Simulation make_simulation(bool load_control) {
  System sys = test::jostled_box();
  for (auto& w : sys.walls) {
    if (w.name == "z0") w.motion = VelocityProfile::constant({0.02, 0, 0});
    if (w.name == "z1")
      w.motion = load_control ? WallMotion{LoadControl{{0, 0, -1}, 2.0, 1e-3, 0.05}}
                              : WallMotion{VelocityProfile::constant({0, 0, -0.01})};
  }
  Simulation sim(std::move(sys), 2e-5);  // a thin skin: rebuilds inside the runs
  sim.setup();
  return sim;
}

struct State {
  std::vector<Vec3> x, v, w, f;
  std::vector<double> history;
  std::vector<Vec3> wall_velocity, wall_displacement, wall_force, wall_torque;
  std::vector<double> wall_work;
  double time = 0.0;
};

State state_of(const Simulation& sim) {
  const auto& s = sim.system();
  State st{s.particles.position, s.particles.velocity, s.particles.angular_velocity, s.particles.force,
           sim.neighbors().pairs().history, {}, {}, {}, {}, {}, s.time};
  for (const auto& w : s.walls) {
    st.wall_velocity.push_back(w.velocity);
    st.wall_displacement.push_back(w.displacement);
    st.wall_force.push_back(w.force);
    st.wall_torque.push_back(w.torque);
    st.wall_work.push_back(w.work);
  }
  return st;
}

void expect_same_bits(const State& a, const State& b) {
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.v, b.v));
  EXPECT_TRUE(same_bits(a.w, b.w));
  EXPECT_TRUE(same_bits(a.f, b.f));
  EXPECT_TRUE(same_bits(a.history, b.history));
  EXPECT_TRUE(same_bits(a.wall_velocity, b.wall_velocity));
  EXPECT_TRUE(same_bits(a.wall_displacement, b.wall_displacement));
  EXPECT_TRUE(same_bits(a.wall_force, b.wall_force));
  EXPECT_TRUE(same_bits(a.wall_torque, b.wall_torque));
  EXPECT_TRUE(same_bits(a.wall_work, b.wall_work));
  EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof(double)), 0);
}

// Threads, and whether the lid is under load control.
class Advance : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(Advance, StepsRunInOneCallHaveTheBitsOfOneStepAtATime) {
  const auto [threads, load_control] = GetParam();
  omp_set_num_threads(threads);
  constexpr int kSteps = 3000;
  Simulation one = make_simulation(load_control);
  for (int s = 0; s < kSteps; ++s) one.step();
  Simulation many = make_simulation(load_control);
  ASSERT_EQ(many.system().particles.owned(), 2548u);
  // Unequal runs, as an output schedule gives them.
  for (const int n : {1, 2, 1997, 1000}) EXPECT_EQ(many.advance(n), n);
  EXPECT_GE(many.neighbors().rebuild_count(), 2);
  long touching = 0;
  for (const auto c : many.system().particles.contact_count) touching += c;
  EXPECT_GT(touching, 500);  // hundreds of contacts act at the end
  EXPECT_GT(std::abs(many.system().walls.back().velocity.z), 0.0);  // the lid moves
  const auto& walls = many.system().walls;
  const auto floor = std::find_if(walls.begin(), walls.end(), [](const Wall& w) { return w.name == "z0"; });
  ASSERT_NE(floor, walls.end());
  EXPECT_NE(floor->work, 0.0);  // the grains rub on the sliding floor
  expect_same_bits(state_of(one), state_of(many));
}

TEST_P(Advance, StopsAfterTheStepThatSawTheStopFlagWithTheStateOfThatStep) {
  const auto [threads, load_control] = GetParam();
  omp_set_num_threads(threads);
  Simulation one = make_simulation(load_control);
  for (int s = 0; s < 11; ++s) one.step();
  Simulation many = make_simulation(load_control);
  EXPECT_EQ(many.advance(10), 10);
  volatile std::sig_atomic_t stop = 1;
  many.watch_stop(&stop);
  EXPECT_EQ(many.advance(1000), 1);
  EXPECT_TRUE(many.stop_requested());
  expect_same_bits(state_of(one), state_of(many));
}

INSTANTIATE_TEST_SUITE_P(ThreadsAndLids, Advance, ::testing::Combine(::testing::Values(1, 2), ::testing::Bool()),
                         [](const auto& info) {
                           return std::to_string(std::get<0>(info.param)) + "_threads_" +
                                  (std::get<1>(info.param) ? "pressed_lid" : "driven_lid");
                         });

}  // namespace
}  // namespace sable
