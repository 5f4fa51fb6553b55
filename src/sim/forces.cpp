#include "sable/sim/forces.hpp"

#include "sable/core/parallel.hpp"

#include <omp.h>

#include <algorithm>
#include <span>
#include <stdexcept>
#include <vector>

#include "sable/neighbor/colored_traversal.hpp"
#include "sable/sim/dry_pair_batch.hpp"
#include "sable/sim/pair_interaction.hpp"
#include "sable/sim/wall_contacts.hpp"

namespace sable {

namespace {

// The resultants of grains [first, last) zeroed, gravity added, the evaluation's counts reset.
template <bool Water>
void clear_grains(ParticleStore& p, const Vec3& g, std::uint32_t first, std::uint32_t last) {
  for (std::uint32_t i = first; i < last; ++i) {
    p.force[i] = (1.0 / p.inv_mass[i]) * g;
    p.torque[i] = {};
    p.contact_count_next[i] = 0;
    if constexpr (Water) p.water_change[i] = 0.0;
  }
}

template <class Law>
constexpr bool holds_water_v = std::decay_t<Law>::holds_water;

// Any scene's pairs, one at a time: the law decides which act (a cohesive pair may act at a gap).
template <class Law>
struct PairsOneAtATime {
  const Law& law;
  ParticleStore& p;
  PairList& list;
  DeepestOverlap& deepest;
  bool energy;  // the scene keeps energy accounts
  void offer(std::uint32_t i, std::uint32_t j, std::uint32_t k) {
    if (!law.may_act(p, i, j, list.state(k))) return;
    double water_before = 0.0;
    if constexpr (Law::holds_water) water_before = law.bridge_water(list.state(k));
    const PairOutcome out = law.pair(p, i, j, list.state(k));
    // Cells of one color never share a grain, so the water of i and j is ours to move.
    if constexpr (Law::holds_water) law.exchange_water(p, i, j, water_before, law.bridge_water(list.state(k)));
    if (!out.acting) return;
    const double half_dt = 0.5 * law.dt;
    add_pair_to_grains(p, deepest, i, j, out.g.touching(), out.g.overlap(), out.force_on_i(), cross(out.g.normal, out.tangential),
                       out.normal.damping * out.g.overlap_rate, dot(out.tangential, out.g.tangential_velocity), half_dt,
                       energy);
    if constexpr (Law::cohesive) {  // a dry scene pays nothing for cohesion
      if (!energy) return;
      const double coh = out.cohesion * out.g.overlap_rate * half_dt;
      p.work_cohesion[i] += coh;
      p.work_cohesion[j] += coh;
    }
  }
  void flush() {}
};

// A grain's wall contacts one at a time; WallBatch (sim/wall_batch.hpp) is the batched twin.
template <class Law>
struct WallsOneAtATime {
  const Law& law;
  ParticleStore& p;
  PairList& list;
  const std::vector<Wall>& walls;
  WallReactions& reactions;
  DeepestOverlap& deepest;
  bool energy;
  void offer_grain(std::uint32_t i) { wall_contacts_of_grain(law, p, list, walls, i, reactions, deepest, energy); }
  void flush() {}
};

// What a thread does with each block it runs: the block's pair entries, then the wall contacts of
// the block's grains, while they are in its cache. Pair and wall batches are flushed in an order
// that keeps, for every grain, its pair contributions of a color before its wall contributions
// (the pairs are flushed before a block's first wall contact is offered, and a wall batch holds
// only grains whose blocks are done): the same bits for any batch boundary and thread count.
// Rows: the pair list, or the near list that stands in for it (neighbor/near_list.hpp).
template <class Rows, class Pairs, class Walls>
struct ContactWorker {
  const CellBinning& bins;
  const Rows& pair_rows;
  const PairList& wall_list;
  Pairs pairs;
  Walls walls;
  void block(const CellBinning::Block& b) {
    for_each_pair_in_block(bins, pair_rows, b, [this](std::uint32_t i, std::uint32_t j, std::uint32_t k) { pairs.offer(i, j, k); });
    bool flushed = false;
    for_each_wall_row_in_block(bins, wall_list, b, [this, &flushed](std::uint32_t i) {
      if (!flushed) pairs.flush();
      flushed = true;
      walls.offer_grain(i);
    });
  }
  void color_done() {
    pairs.flush();
    walls.flush();
  }
};

// Every block's pairs and wall contacts, color after color (neighbor/colored_traversal.hpp), each
// thread with its own pair and wall parts; before(first, last) on each thread's share first. With
// the ghosts in flight, the blocks that need none of them run while they travel: on one thread
// polling after each block, on several in a traversal of their own (MPI is called outside the
// threads' region: the rank's update is then written in between the two traversals).
template <class Rows, class MakePairs, class MakeWalls, class Before>
void traverse_contacts(NeighborSearch& nb, const TraversalPlan& plan, const Rows& pair_rows,
                                          const PairList& walls, MakePairs&& make_pairs, MakeWalls&& make_walls,
                                          Before&& before, const GhostsInFlight* in_flight, ThreadTeam* team,
                                          const ThreadTail* tail) {
  const CellBinning& bins = nb.bins();
  auto make_worker = [&] {
    using Worker = ContactWorker<Rows, decltype(make_pairs()), decltype(make_walls())>;
    return Worker{bins, pair_rows, walls, make_pairs(), make_walls()};
  };
  if (in_flight != nullptr && !plan.split) {
    for_each_block_around_ghosts(bins, nb.ghost_waits(), plan.particles, make_worker, before, in_flight->arrived,
                                 in_flight->finish);
    return;
  }
  if (in_flight != nullptr && plan.split) {
    for_each_block_colored(bins, nb.ghost_phase(false), make_worker, before, team);
    in_flight->finish();
    for_each_block_colored(bins, nb.ghost_phase(true), make_worker, [](std::uint32_t, std::uint32_t) {}, team);
    return;
  }
  for_each_block_colored(bins, plan, make_worker, before, team, tail);
}

}  // namespace

void clear_and_apply_gravity(System& sys) {
  // A dry scene's water_change stays zero: it is neither cleared nor applied.
  auto& p = sys.particles;
  with_interaction(sys.laws, sys.dt, [&](const auto& law) {
    constexpr bool water = holds_water_v<decltype(law)>;
    const long n = static_cast<long>(p.size());
#pragma omp parallel for schedule(static) if (n >= static_cast<long>(kParallelParticles))
    for (long i = 0; i < n; ++i) clear_grains<water>(p, sys.gravity, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1));
    return 0;
  });
}

void compute_contact_forces(System& sys, NeighborSearch& nb, PairKernel kernel) {
  sum_wall_resultants(sys, contact_forces_of_rank(sys, nb, kernel));
}

WallResultants contact_forces_of_rank(System& sys, NeighborSearch& nb, PairKernel kernel, const GhostsInFlight* in_flight,
                                      ThreadTeam* team, const ThreadTail* tail, bool* tail_ran) {
  if (tail_ran != nullptr) *tail_ran = false;
  auto& p = sys.particles;
  PairList& pairs = nb.pairs();
  PairList& wall_list = nb.walls();
  // The traversal's shares, which also zero the grains, cover the particles of the last rebuild.
  const TraversalPlan& plan = nb.plan(omp_get_max_threads());
  if (plan.particles != p.size())
    throw std::logic_error("compute_contact_forces: the particles changed since the lists were built (rebuild first)");
  const Vec3 g = sys.gravity;
  const std::size_t nw = sys.walls.size();
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  std::vector<WallReactions> reactions(threads, WallReactions(nw));
  // One cache line per thread: the threads update theirs at every batch of contacts.
  struct alignas(64) ThreadDeepest {
    DeepestOverlap value;
  };
  std::vector<ThreadDeepest> deepest(threads);
  const bool batched = kernel == PairKernel::batched || (kernel == PairKernel::automatic && kBatchContacts);
  const bool energy = sys.energy_accounts;
  with_interaction(sys.laws, sys.dt, [&](const auto& law) {
    using Law = std::decay_t<decltype(law)>;
    // Each thread zeroes the grains of its share inside the traversal's parallel region.
    auto clear = [&p, g](std::uint32_t first, std::uint32_t last) { clear_grains<Law::holds_water>(p, g, first, last); };
    // Called by each thread in the traversal's parallel region: the thread's own sums.
    auto thread_reactions = [&reactions]() -> WallReactions& { return reactions[static_cast<std::size_t>(omp_get_thread_num())]; };
    auto thread_deepest = [&deepest]() -> DeepestOverlap& { return deepest[static_cast<std::size_t>(omp_get_thread_num())].value; };
    // The tail runs inside the traversal only where nothing after it reads the grains' positions
    // (a near list's filter does) and one region runs every block (no ghosts in flight).
    auto with_walls = [&](const auto& rows, auto&& make_pairs, bool tail_allowed = true) {
      const ThreadTail* t = tail_allowed && in_flight == nullptr && plan.split ? tail : nullptr;
      if (tail_ran != nullptr) *tail_ran = t != nullptr;
      if (batched) {
        traverse_contacts(nb, plan, rows, wall_list, make_pairs, [&] {
          WallReactions& r = thread_reactions();
          return WallBatch<Law>(law, p, wall_list, sys.walls, r.force, r.torque, thread_deepest(), energy);
        }, clear, in_flight, team, t);
      } else {
        traverse_contacts(nb, plan, rows, wall_list, make_pairs,
                                 [&] {
                                   return WallsOneAtATime<Law>{law, p, wall_list, sys.walls, thread_reactions(),
                                                               thread_deepest(), energy};
                                 },
                                 clear, in_flight, team, t);
      }
    };
    if constexpr (!Law::cohesive) {
      if (batched) {
        // Only touching pairs act: the near list may stand in for the whole list. A pass over the
        // whole list (which forgets the histories of the pairs apart) is followed by a new filter.
        auto make_pairs = [&] { return DryPairBatch<Law>(law, p, pairs, thread_deepest(), energy); };
        NearPairs& near = nb.near();
        const bool with_near = near.usable();
        if (with_near) {
          with_walls(NearRows{pairs, near.list()}, make_pairs);
        } else {
          with_walls(pairs, make_pairs, !near.enabled());
          if (near.enabled()) near.filter(pairs, p, team);
        }
        near.evaluated(with_near);
        return 0;
      }
    }
    nb.near().invalidate();  // histories of pairs apart are the law's to keep
    with_walls(pairs, [&] { return PairsOneAtATime<Law>{law, p, pairs, thread_deepest(), energy}; });
    nb.near().evaluated(false);
    return 0;
  });
  sys.deepest_overlap = DeepestOverlap{};
  for (const ThreadDeepest& d : deepest) sys.deepest_overlap.merge(d.value);
  // Over threads, exactly (order-free), as the sum over ranks will be.
  WallResultants out{std::vector<ExactSum3>(nw), std::vector<ExactSum3>(nw)};
  for (const WallReactions& r : reactions)
    for (std::size_t w = 0; w < nw; ++w) {
      out.force[w].add(r.force[w]);
      out.torque[w].add(r.torque[w]);
    }
  return out;
}

std::vector<ExactSum3> forces_then_torques(const System& sys, WallResultants resultants) {
  const std::size_t nw = sys.walls.size();
  if (resultants.force.size() != nw || resultants.torque.size() != nw)
    throw std::logic_error("wall resultants: one force and one torque per wall expected");
  std::vector<ExactSum3> both = std::move(resultants.force);
  both.insert(both.end(), resultants.torque.begin(), resultants.torque.end());
  return both;
}

void set_wall_resultants(System& sys, std::span<const ExactSum3> forces_then_torques) {
  const std::size_t nw = sys.walls.size();
  if (forces_then_torques.size() != 2 * nw) throw std::logic_error("wall resultants: one force and one torque per wall expected");
  for (std::size_t w = 0; w < nw; ++w) {
    sys.walls[w].force = forces_then_torques[w].value();
    sys.walls[w].torque = forces_then_torques[nw + w].value();
  }
}

void sum_wall_resultants(System& sys, WallResultants resultants) {
  // The load-controlled lid reads these before the next drift. Forces and torques in one
  // reduction, a meeting of the ranks of its own (a scene without load control sums them with
  // the next step's verdict instead: sim/deferred_wall_sum.hpp).
  std::vector<ExactSum3> both = forces_then_torques(sys, std::move(resultants));
  sys.comm.sum(std::span<ExactSum3>(both));
  set_wall_resultants(sys, both);
}

void finish_contact_counts(System& sys) { sys.particles.contact_count.swap(sys.particles.contact_count_next); }

bool holds_water(const System& sys) {
  return with_interaction(sys.laws, sys.dt, [](const auto& law) { return holds_water_v<decltype(law)>; });
}

FieldSet ghost_fields(const System& sys) {
  return with_interaction(sys.laws, sys.dt, [](const auto& law) { return std::decay_t<decltype(law)>::partner_fields; });
}

void apply_water_change(System& sys) {
  if (!holds_water(sys)) return;
  auto& p = sys.particles;
  for (std::size_t i = 0; i < p.owned(); ++i) {
    if (p.water_change[i] == 0.0) continue;
    const double w = p.water[i] + p.water_change[i];
    // More new bridges in one step than the grain had contacts can ask for more than it holds:
    // it gives what it has, and the excess is booked so that the water balance stays exact.
    if (w < 0.0) p.water_created[i] -= w;
    p.water[i] = w > 0.0 ? w : 0.0;
    p.water_change[i] = 0.0;
  }
}

}  // namespace sable
