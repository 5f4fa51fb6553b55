// A run's final state as one rank holds it, and its comparison, bit for bit, with a one-rank run
// of the same system: for the tests run under mpirun over ranks × threads (tests/parallel/).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>
#include <utility>
#include <vector>

#include "sable/sim/measure.hpp"
#include "sable/sim/simulation.hpp"
#include "sable/sim/wetting.hpp"
#include "support/same_bits.hpp"

namespace sable::test {

struct GrainState {
  Vec3 x, v, w, f;
  double water = 0.0;
};

struct Outcome {
  std::map<std::int64_t, GrainState> grains;                // owned by this rank
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<double>> history;  // pairs with an owned grain
  std::vector<Vec3> wall_force;
  std::vector<double> wall_work;
  double balance = 0.0;
  double mean_normal_force = 0.0;  // probes the contacts with ghosts: they must be in sync
  WaterBudget water;
  std::int64_t total = 0;
  std::int64_t ghost_contacts = 0;  // touching pairs of an owned grain and a ghost, over all ranks
  HaloStats halo;
  std::int64_t near_filters = 0, near_evaluations = 0;  // the near list's schedule on this rank
};

// The settings of these runs: no repartition by the ranks' measured speeds, which would come at
// steps that depend on the host (the near list's schedule, compared below, with them).
inline ParallelSettings work_balance(double threshold = 1.2, int block_edge = 0) {
  ParallelSettings par;
  par.rebalance_threshold = threshold;
  par.block_edge = block_edge;
  par.speed_balance.every = 0;
  return par;
}

// Before the steps listed, a repartition in place with these shares (Simulation::repartition_in_place).
struct Repartition {
  int before_step;
  std::vector<double> shares;
};

// probe_every: a series row's probe of the contacts (the ghosts brought up to date, a measurement)
// after every that many steps; 0: steps in calls of advance of 997 and no probe until the end.
inline Outcome run(System sys, int steps, ParallelSettings par = work_balance(),
                   const std::vector<Repartition>& repartitions = {}, int probe_every = 0) {
  Simulation sim(std::move(sys), 4e-5, Distribution::replicated, par);
  sim.setup();
  // As a run's output schedule does: steps in calls of advance, which sum the walls' resultants
  // over the ranks in the next step's verdict, with repartitions between them.
  int done = 0;
  for (const Repartition& r : repartitions) {
    if (r.before_step > done) done += static_cast<int>(sim.advance(r.before_step - done));
    sim.repartition_in_place(r.shares);
  }
  const int chunk = probe_every > 0 ? probe_every : 997;
  while (done < steps) {
    done += static_cast<int>(sim.advance(std::min(steps - done, chunk)));
    if (probe_every > 0) {
      sim.sync_ghosts();
      (void)measure(sim.system(), sim.neighbors());
    }
  }
  sim.sync_ghosts();
  Outcome o;
  const auto& sy = sim.system();
  const auto& p = sy.particles;
  for (std::size_t i = 0; i < p.owned(); ++i)
    o.grains[p.id[i]] = {p.position[i], p.velocity[i], p.angular_velocity[i], p.force[i], p.water[i]};
  const auto& list = sim.neighbors().pairs();
  for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      if (!p.is_owned(i) && !p.is_owned(j)) continue;
      const double rsum = p.radius[i] + p.radius[j];
      if (p.is_owned(i) != p.is_owned(j) && norm2(p.position[i] - p.position[j]) < rsum * rsum) ++o.ghost_contacts;
      std::vector<double> h(list.state(k), list.state(k) + list.width);
      if (p.id[i] > p.id[j]) sy.laws.flip_pair_state(h.data());
      o.history[{std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])}] = h;
    }
  for (const auto& w : sy.walls) {
    o.wall_force.push_back(w.force);
    o.wall_work.push_back(w.work);
  }
  const Measurement m = measure(sy, sim.neighbors());
  o.balance = m.energy.balance();
  o.mean_normal_force = m.contacts.mean_normal_force;
  o.water = water_budget(sy, sim.neighbors());
  o.total = sy.comm.sum(static_cast<std::int64_t>(p.owned()));
  o.ghost_contacts = sy.comm.sum(o.ghost_contacts);
  o.halo = sim.halo().stats();
  o.near_filters = sim.neighbors().near().filters();
  o.near_evaluations = sim.neighbors().near().near_evaluations();
  return o;
}

inline bool same(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }
inline bool same(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// same_schedule: the near list filtered at the steps of the one-rank run (false when the many-rank
// run rebuilt its lists in place, which filters again after).
inline void expect_same_as_one_rank(const Outcome& one, const Outcome& many, const Comm& world, bool same_schedule = true) {
  std::int64_t mismatches = 0;
  for (const auto& [id, g] : many.grains) {
    const auto it = one.grains.find(id);
    if (it == one.grains.end() || !same(g.x, it->second.x) || !same(g.v, it->second.v) || !same(g.w, it->second.w) ||
        !same(g.f, it->second.f) || !same(g.water, it->second.water))
      ++mismatches;
  }
  for (const auto& [key, h] : many.history) {
    const auto it = one.history.find(key);
    if (it == one.history.end() || !same_bits(h, it->second))  // laws without history: empty vectors
      ++mismatches;
  }
  EXPECT_EQ(world.sum(mismatches), 0) << "grains or contacts differ from the one-rank run";
  EXPECT_EQ(many.total, static_cast<std::int64_t>(one.grains.size())) << "every grain owned by exactly one rank";
  ASSERT_EQ(many.wall_force.size(), one.wall_force.size());
  for (std::size_t w = 0; w < many.wall_force.size(); ++w) {
    EXPECT_TRUE(same(many.wall_force[w], one.wall_force[w]));
    EXPECT_TRUE(same(many.wall_work[w], one.wall_work[w]));
  }
  EXPECT_TRUE(same(many.balance, one.balance));
  EXPECT_TRUE(same(many.mean_normal_force, one.mean_normal_force));
  EXPECT_TRUE(same(many.water.total(), one.water.total()));
  EXPECT_EQ(many.water.bridges, one.water.bridges);
  // Every rank filters its near list at the steps one rank does (the ranks share the fastest
  // grain's speed): no rank's pass over its whole list keeps the others waiting.
  if (!same_schedule) return;
  EXPECT_EQ(many.near_filters, one.near_filters);
  EXPECT_EQ(many.near_evaluations, one.near_evaluations);
}

}  // namespace sable::test
