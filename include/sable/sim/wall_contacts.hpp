// Grain–wall contacts, grain by grain: each grain's wall list entries in list order, batched
// (sim/wall_batch.hpp) or one at a time (the same bits), the walls' reactions into the caller's
// exact sums (one per wall, order-free). The force phase (src/sim/forces.cpp) runs a block's wall
// contacts in the pair traversal, right after the block's pairs, while its grains are in the cache:
// a pass of its own read the grains that touch a wall scattered over the whole store (a tenth of
// the step on 108 000 grains, docs/performance.md).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sable/core/exact_sum.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/verlet_list.hpp"
#include "sable/sim/pair_interaction.hpp"
#include "sable/sim/wall_batch.hpp"
#include "sable/walls/wall.hpp"

namespace sable {

// The walls' resultants from one thread's grains: the grains' push on each wall and its torque.
struct WallReactions {
  std::vector<ExactSum3> force, torque;
  explicit WallReactions(std::size_t walls = 0) : force(walls), torque(walls) {}
};

// Grain i's wall contacts one at a time, in list order.
template <class Law>
void wall_contacts_of_grain(const Law& law, ParticleStore& p, PairList& list, const std::vector<Wall>& walls,
                            std::uint32_t i, WallReactions& r, DeepestOverlap& deepest, bool energy) {
  for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
    const std::uint32_t wi = list.partner[k];
    const Wall& w = walls[wi];
    const PairOutcome out = law.wall(p, i, w, list.state(k));
    if (!out.acting) continue;
    add_wall_contact_to_grain(p, deepest, i, w, r.force[wi], r.torque[wi], out.g.overlap(), out.g.normal, out.force_on_i(),
                              cross(out.g.normal, out.tangential), out.normal.damping * out.g.overlap_rate,
                              dot(out.tangential, out.g.tangential_velocity), law.dt, energy);
  }
}

// body(i) for the owned grains of a block (those with a wall list row), in storage order.
template <class Body>
void for_each_wall_row_in_block(const CellBinning& bins, const PairList& list, const CellBinning::Block& block,
                                Body&& body) {
  const auto rows = static_cast<std::uint32_t>(list.row_start.size() - 1);
  for (std::uint32_t ci = block.first; ci < block.last; ++ci) {
    const int c = bins.cells[ci];
    const std::uint32_t last = std::min(bins.end(c), rows);
    for (std::uint32_t i = bins.begin(c); i < last; ++i)
      if (list.row_start[i + 1] > list.row_start[i]) body(i);
  }
}

}  // namespace sable
