// The threads' shares of the grains, between rebuilds (sim/neighbor_search.hpp,
// NeighborSearch::rebalance_threads; sim/integrator.hpp, kick_drift's shares): the traversal's
// shares follow the threads' measured speeds without new lists, the kick-drift pass follows the
// traversal's shares, and neither changes a bit of any result.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "sable/sim/forces.hpp"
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

class ThreadBalance : public ::testing::Test {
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

TEST_F(ThreadBalance, TheKickDriftMovesEveryGrainTheSameWhicheverThreadMovesIt) {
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

struct Evaluation {
  std::vector<Vec3> force, torque, wall_force;
  std::vector<double> history;
};

Evaluation evaluate(const Simulation& sim, NeighborSearch nb) {
  System sys = sim.system();
  compute_contact_forces(sys, nb, PairKernel::automatic);
  Evaluation e{sys.particles.force, sys.particles.torque, {}, nb.pairs().history};
  for (const auto& w : sys.walls) e.wall_force.push_back(w.force);
  return e;
}

// What thread t would have reported after a traversal at `speed` work per second.
std::vector<ThreadLoad> loads_at(const TraversalPlan& plan, const std::vector<double>& speed) {
  std::vector<ThreadLoad> load;
  for (std::size_t t = 0; t < plan.share_work.size(); ++t)
    load.push_back({static_cast<double>(plan.share_work[t]) / speed[t], plan.share_work[t]});
  return load;
}

// The simulation's neighbor search with its plan for two threads made afresh (through a plan for
// one): equal shares, nothing measured.
NeighborSearch with_equal_shares(const Simulation& sim) {
  NeighborSearch nb = sim.neighbors();
  nb.plan(1);
  nb.plan(2);
  return nb;
}

double first_fraction(const TraversalPlan& plan) {
  return static_cast<double>(plan.share_work[0]) / static_cast<double>(plan.share_work[0] + plan.share_work[1]);
}

TEST_F(ThreadBalance, ASlowerThreadGetsLessWorkWithoutNewListsAndTheForcesKeepTheirBits) {
  const Simulation sim = jostled_lattice();
  NeighborSearch nb = with_equal_shares(sim);
  const TraversalPlan before = nb.plan();
  ASSERT_TRUE(before.split);
  const std::int64_t rebuilds = nb.rebuild_count();
  // Thread 1 ran at 1/1.45 of thread 0's speed, as a core the host shares with another guest.
  nb.add_load(loads_at(before, {1.45e9, 1.0e9}));
  ASSERT_TRUE(nb.rebalance_threads(1e6));  // a saving worth the plan over a million traversals
  const TraversalPlan& after = nb.plan();
  // Halfway from equal shares to the speeds' 0.59, to within a block's work.
  const double speeds_call_for = 1.45 / 2.45, halfway = 0.5 * 0.5 + 0.5 * speeds_call_for;
  EXPECT_NEAR(first_fraction(after), halfway, 0.02);
  EXPECT_GT(after.share_edge[1], before.share_edge[1]);
  EXPECT_EQ(after.share_edge.back(), before.share_edge.back());
  EXPECT_EQ(nb.rebuild_count(), rebuilds);
  const Evaluation a = evaluate(sim, sim.neighbors());
  const Evaluation b = evaluate(sim, nb);
  EXPECT_TRUE(same_bits(a.force, b.force));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.wall_force, b.wall_force));
  EXPECT_TRUE(same_bits(a.history, b.history));
}

TEST_F(ThreadBalance, AThreadThatLosesSomeTraversalsToTheHostKeepsItsShare) {
  const Simulation sim = jostled_lattice();
  NeighborSearch nb = with_equal_shares(sim);
  const TraversalPlan before = nb.plan();
  ASSERT_TRUE(before.split);
  // Thread 1's core is shared in time slices: in one traversal of five it waits for the core
  // (1/20 of the speed), in the others it runs as fast as thread 0. Its total speed is 0.45 of
  // the two threads' (it would get less work); its median speed is thread 0's.
  for (int k = 0; k < 100; ++k) nb.add_load(loads_at(before, {1.0e9, k % 5 == 0 ? 0.05e9 : 1.0e9}));
  EXPECT_FALSE(nb.rebalance_threads(1e6));  // nothing to save, however long
  EXPECT_EQ(nb.plan().share_edge, before.share_edge);
  // The same core slower at every traversal gets less work.
  for (int k = 0; k < 100; ++k) nb.add_load(loads_at(before, {1.0e9, 0.7e9}));
  EXPECT_TRUE(nb.rebalance_threads(1e6));
  EXPECT_GT(nb.plan().share_edge[1], before.share_edge[1]);
}

TEST_F(ThreadBalance, ARebuildGivesTheSharesOfTheMedianSpeedsNotOfTheTotals) {
  const Simulation sim = jostled_lattice();
  System sys = sim.system();
  NeighborSearch nb = with_equal_shares(sim);
  const TraversalPlan before = nb.plan();
  ASSERT_TRUE(before.split);
  // Thread 1's core shared in time slices (one traversal in five at 1/20 of the speed): its total
  // speed would call for 0.45 of the work; the lists' rebuild keeps its half.
  for (int k = 0; k < 100; ++k) nb.add_load(loads_at(before, {1.0e9, k % 5 == 0 ? 0.05e9 : 1.0e9}));
  nb.rebuild(sys);
  EXPECT_NEAR(first_fraction(nb.plan()), 0.5, 0.02);
  // Slower at every traversal: the rebuild moves its share halfway to its speed's.
  for (int k = 0; k < 100; ++k) nb.add_load(loads_at(nb.plan(), {1.45e9, 1.0e9}));
  nb.rebuild(sys);
  EXPECT_NEAR(first_fraction(nb.plan()), 0.5 * 0.5 + 0.5 * 1.45 / 2.45, 0.02);
  // With nothing measured since, the next rebuild keeps that aim instead of going back to halves.
  const double kept = first_fraction(nb.plan());
  nb.rebuild(sys);
  EXPECT_NEAR(first_fraction(nb.plan()), kept, 0.02);
}

TEST_F(ThreadBalance, ThreadsOfOneSpeedOrUnmeasuredKeepTheirShares) {
  const Simulation sim = jostled_lattice();
  NeighborSearch nb = with_equal_shares(sim);
  const TraversalPlan before = nb.plan();
  ASSERT_TRUE(before.split);
  EXPECT_FALSE(nb.rebalance_threads(1e6));  // nothing measured since the plan
  ASSERT_GT(nb.plan_seconds(), 0.0);
  // Speeds 1 % apart: over one traversal the next plan would save ~0.03 µs, less than any plan
  // costs; over a million, far more.
  nb.add_load(loads_at(before, {1.0e9, 1.01e9}));
  EXPECT_FALSE(nb.rebalance_threads(1.0));
  EXPECT_EQ(nb.plan().share_edge, before.share_edge);
  nb.add_load(loads_at(before, {1.0e9, 1.01e9}));
  EXPECT_TRUE(nb.rebalance_threads(1e6));
  // A steady speed ratio calls for plans only until halving the gap to its shares no longer pays
  // for a plan, whatever the shares whole blocks allow.
  nb = with_equal_shares(sim);
  int plans = 0, late_plans = 0;
  for (int look = 0; look < 40; ++look) {
    nb.add_load(loads_at(nb.plan(), {1.3e9, 1.0e9}));
    const bool planned = nb.rebalance_threads(1e5);
    plans += planned ? 1 : 0;
    late_plans += planned && look >= 30 ? 1 : 0;
  }
  EXPECT_GE(plans, 2);
  EXPECT_EQ(late_plans, 0) << plans << " plans";
  EXPECT_NEAR(first_fraction(nb.plan()), 1.3 / 2.3, 0.01);
  nb = with_equal_shares(sim);
  EXPECT_EQ(nb.plan().share_edge, before.share_edge);
  // Each look measures afresh: a slow interval already looked at (here with nothing ahead to
  // save for) does not count again; with the next, equal one it would call for 0.54.
  nb.add_load(loads_at(before, {1.45e9, 1.0e9}));
  EXPECT_FALSE(nb.rebalance_threads(0.0));
  nb.add_load(loads_at(before, {1.0e9, 1.0e9}));
  EXPECT_FALSE(nb.rebalance_threads(1e6));
  EXPECT_EQ(nb.plan().share_edge, before.share_edge);
}

// The step times' per-thread seconds (sable run --step-times): one entry per thread for each step
// of an advance, each thread's work inside the step's contact phase, none for the steps before
// the times were asked for.
TEST_F(ThreadBalance, EachThreadsSecondsOfWorkFitInsideItsStepsContactPhase) {
  Simulation sim = jostled_lattice();
  ASSERT_TRUE(sim.neighbors().plan().split);
  sim.keep_step_times(true);
  constexpr int kSteps = 30;
  ASSERT_EQ(sim.advance(kSteps), kSteps);
  const auto& steps = sim.step_times();
  const auto& threads = sim.thread_seconds();
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(kSteps));
  ASSERT_EQ(threads.size(), steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k) {
    ASSERT_EQ(threads[k].size(), 2u) << "step " << k;
    const double contact = steps[k].seconds(Phase::contact_forces);
    for (const double t : threads[k]) {
      EXPECT_GT(t, 0.0) << "step " << k;
      EXPECT_LE(t, contact + 1e-6) << "step " << k;  // two clocks, each to a microsecond or better
    }
  }
}

}  // namespace
}  // namespace sable
