#include "sable/sim/forces.hpp"

#include "sable/core/parallel.hpp"

#include <omp.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "sable/neighbor/colored_traversal.hpp"
#include "sable/sim/dry_pair_batch.hpp"
#include "sable/sim/pair_interaction.hpp"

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
    p.deepest_overlap[i] = 0.0;
  }
}

template <class Law>
constexpr bool holds_water_v = std::decay_t<Law>::holds_water;

// Any scene's pairs, one at a time: the law decides which act (a cohesive pair may act at a gap).
template <class Law, class Before>
void pairs_one_at_a_time(const Law& law, ParticleStore& p, PairList& list, const NeighborSearch& nb, Before&& before) {
  for_each_pair_colored(nb.bins(), list, nb.plan(), [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
    if (!law.may_act(p, i, j, list.state(k))) return;
    double water_before = 0.0;
    if constexpr (Law::holds_water) water_before = law.bridge_water(list.state(k));
    const PairOutcome out = law.pair(p, i, j, list.state(k));
    // Cells of one color never share a grain, so the water of i and j is ours to move.
    if constexpr (Law::holds_water) law.exchange_water(p, i, j, water_before, law.bridge_water(list.state(k)));
    if (!out.acting) return;
    const double half_dt = 0.5 * law.dt;
    add_pair_to_grains(p, i, j, out.g.touching(), out.g.overlap(), out.force_on_i(), cross(out.g.normal, out.tangential),
                       out.normal.damping * out.g.overlap_rate, dot(out.tangential, out.g.tangential_velocity), half_dt);
    if constexpr (Law::cohesive) {  // a dry scene pays nothing for cohesion
      const double coh = out.cohesion * out.g.overlap_rate * half_dt;
      p.work_cohesion[i] += coh;
      p.work_cohesion[j] += coh;
    }
  }, before);
}

// A dry scene's touching pairs in batches, each thread its own (sim/dry_pair_batch.hpp).
template <class Law, class Before>
void dry_pairs_batched(const Law& law, ParticleStore& p, PairList& list, const NeighborSearch& nb, Before&& before) {
  struct BatchWorker {
    const CellBinning& bins;
    PairList& list;
    DryPairBatch<Law> batch;
    void block(const CellBinning::Block& b) {
      for_each_pair_in_block(bins, list, b, [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) { batch.offer(i, j, k); });
    }
    void color_done() { batch.flush(); }
  };
  for_each_block_colored(nb.bins(), nb.plan(), [&] { return BatchWorker{nb.bins(), list, DryPairBatch<Law>(law, p, list)}; },
                         before);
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

void compute_pair_forces(System& sys, NeighborSearch& nb, PairKernel kernel) {
  auto& p = sys.particles;
  PairList& list = nb.pairs();
  // The traversal's shares, which also zero the grains, cover the particles of the last rebuild.
  if (nb.plan().particles != p.size())
    throw std::logic_error("compute_pair_forces: the particles changed since the lists were built (rebuild first)");
  const Vec3 g = sys.gravity;
  with_interaction(sys.laws, sys.dt, [&](const auto& law) {
    using Law = std::decay_t<decltype(law)>;
    // Each thread zeroes the grains of its share inside the traversal's parallel region.
    auto clear = [&p, g](std::uint32_t first, std::uint32_t last) { clear_grains<Law::holds_water>(p, g, first, last); };
    const bool batched = kernel == PairKernel::batched || (kernel == PairKernel::automatic && kBatchContacts);
    if constexpr (!Law::cohesive) {
      if (batched) {
        dry_pairs_batched(law, p, list, nb, clear);
        return 0;
      }
    }
    pairs_one_at_a_time(law, p, list, nb, clear);
    return 0;
  });
}

void finish_contact_counts(System& sys) { sys.particles.contact_count.swap(sys.particles.contact_count_next); }

void apply_water_change(System& sys) {
  const bool water = with_interaction(sys.laws, sys.dt, [](const auto& law) { return holds_water_v<decltype(law)>; });
  if (!water) return;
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
