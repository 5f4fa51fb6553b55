// Read-only visits of every acting contact, for measurements and snapshots. Each contact is
// evaluated with the scene's laws on a copy of its history, so probing never changes the run.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "sable/sim/neighbor_search.hpp"
#include "sable/sim/pair_interaction.hpp"
#include "sable/sim/system.hpp"

namespace sable {

struct ContactView {
  std::uint32_t i = 0;
  std::uint32_t j = 0;       // partner grain, or wall index when is_wall
  bool is_wall = false;
  const PairOutcome* outcome = nullptr;
  const double* history = nullptr;  // the stored history (width doubles)
  int history_width = 0;
  double elastic_energy = 0.0;      // J, normal spring + tangential spring
  double tangential_elastic_energy = 0.0;  // J
};

// The rows of the lists (one per grain, ghosts included): for_each_contact_in_rows' range.
inline std::uint32_t contact_rows(const NeighborSearch& nb) {
  return static_cast<std::uint32_t>(std::max(nb.pairs().row_start.size(), nb.walls().row_start.size()) - 1);
}

// Calls f(const ContactView&) for every grain–grain and grain–wall contact that acts in the rows
// [first, last) of the lists (the contacts of grains first..last-1 with their list partners),
// serially, in storage order: the grain pairs, then the wall contacts. On several ranks each rank
// visits the contacts it counts (a pair on two ranks is visited by the owner of its grain of
// smaller id), so that sums over ranks count each once.
template <class F>
void for_each_contact_in_rows(const System& sys, const NeighborSearch& nb, std::uint32_t first, std::uint32_t last,
                              F&& f) {
  const auto& p = sys.particles;
  with_interaction(sys.laws, sys.dt, [&](const auto& law) {
    using Law = std::decay_t<decltype(law)>;
    using N = typename std::decay_t<decltype(law.normal)>::law;
    using T = typename std::decay_t<decltype(law.tangential)>::law;
    auto visit_list = [&](const PairList& list, bool walls) {
      std::vector<double> copy(static_cast<std::size_t>(list.width));
      const auto rows = static_cast<std::uint32_t>(list.row_start.size() - 1);
      for (std::uint32_t i = first; i < std::min(last, rows); ++i) {
        for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
          const std::uint32_t j = list.partner[k];
          if (!walls && !p.counts_pair(i, j)) continue;
          std::copy_n(list.state(k), list.width, copy.data());
          PairOutcome out = walls ? law.wall(p, i, sys.walls[j], copy.data()) : law.pair(p, i, j, copy.data());
          if (!out.acting) continue;
          ContactView v{i, j, walls, &out, list.state(k), list.width, 0.0, 0.0};
          if (out.g.touching()) {
            const int mj = walls ? sys.walls[j].material : p.material[j];
            // Here, not in the force loop, which has no use for it.
            out.kn = N::stiffness(law.normal.table(p.material[i], mj), out.g.overlap(), out.g.r_eff);
            v.tangential_elastic_energy = T::elastic_energy(law.tangential.table(p.material[i], mj), out.kt, list.state(k));
            v.elastic_energy = N::elastic_energy(law.normal.table(p.material[i], mj), out.g) + v.tangential_elastic_energy;
          }
          f(v);
        }
      }
    };
    visit_list(nb.pairs(), false);
    visit_list(nb.walls(), true);
    (void)sizeof(Law);
    return 0;
  });
}

// Every contact that acts (all rows).
template <class F>
void for_each_contact(const System& sys, const NeighborSearch& nb, F&& f) {
  for_each_contact_in_rows(sys, nb, 0, contact_rows(nb), std::forward<F>(f));
}

}  // namespace sable
