// Keeps the pair and wall lists valid: decides when a rebuild is due (largest displacement since
// the last one above half the skin; the caller agrees over the ranks), then sorts the particles by cell, rebuilds both
// lists and carries every active contact history over by global ids. On several ranks the
// simulation runs migration and the ghost build between the steps of a rebuild:
//   archive → (drop ghosts, migrate) → sort_owned → (build ghosts) → build_lists.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/cell_grid.hpp"
#include "sable/neighbor/colored_traversal.hpp"
#include "sable/neighbor/contact_history.hpp"
#include "sable/neighbor/near_list.hpp"
#include "sable/neighbor/search_range.hpp"
#include "sable/neighbor/verlet_list.hpp"
#include "sable/sim/system.hpp"

namespace sable {

// Every grain–grain contact of `list` with a history, as f(i, j, a, b, state): the storage indices,
// the smaller and larger global id, and the history seen from grain a (flipped when i is not a).
// `state` points to scratch valid during the call. Archives and snapshots read the lists this way.
template <class F>
void for_each_active_pair(const System& sys, const PairList& list, F&& f) {
  if (list.width == 0) return;
  const auto& p = sys.particles;
  std::vector<double> s(static_cast<std::size_t>(list.width));
  for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const double* st = list.state(k);
      if (!is_active(st, list.width)) continue;
      const std::uint32_t j = list.partner[k];
      std::copy_n(st, list.width, s.begin());
      if (p.id[i] > p.id[j]) sys.laws.flip_pair_state(s.data());
      f(i, j, std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]), static_cast<const double*>(s.data()));
    }
}

// Bounds of the near list's margin as fractions of the skin (neighbor/near_list.hpp): at 0.05 the
// peer cases run as fast as with a list of no near misses at all, and a pour of falling grains,
// whose margin grows with their speed, as fast as without a near list (docs/performance.md).
inline constexpr double kNearMarginLeast = 0.05;
inline constexpr double kNearMarginMost = 0.5;

class NeighborSearch {
 public:
  NeighborSearch() = default;
  // skin (m): extra distance in the lists so that they stay valid for several steps.
  // The grid is the same on every rank: it depends on the global count and largest radius.
  NeighborSearch(const System& sys, double skin);

  // On this rank's particles and the walls; no communication. drift2: the largest squared
  // displacement of an owned grain since the last rebuild (kick_drift measures it as it moves them).
  bool rebuild_due(const System& sys, double drift2) const;
  // A whole rebuild on one rank (no ghosts).
  void rebuild(System& sys);

  // The steps of a rebuild. archive: the active history of the current lists, by global ids.
  HistoryArchives archive(const System& sys) const;
  // Chooses the traversal blocks for the grains' extent (collective), then sorts the owned
  // particles by (block, cell, id).
  void sort_owned(System& sys);
  // Bins owned particles and ghosts, builds both lists and restores their history. Then the
  // positions become the positions at build, unless keep_build_positions (a restart, whose
  // particles already carry theirs).
  void build_lists(System& sys, const HistoryArchives& history, bool keep_build_positions = false);

  const CellGrid& grid() const { return grid_; }
  const CellBinning& bins() const { return bins_; }
  // How threads split the pair traversal; made with the lists for omp_get_max_threads() threads,
  // and made again when asked for another count.
  const TraversalPlan& plan() const { return plan_; }
  const TraversalPlan& plan(int threads);
  // Which blocks need the ghosts' update, for a rank that computes while it travels; made with the
  // lists (no block waits when there are no ghosts).
  const GhostWaits& ghost_waits() const { return ghost_waits_; }
  // The current (split) plan's blocks that need no ghost (late = false) or wait for them
  // (ghost_phase_plan), made when first asked for after the plan or the lists change.
  const TraversalPlan& ghost_phase(bool late);
  PairList& pairs() { return pairs_; }
  const PairList& pairs() const { return pairs_; }
  // Wall list: entry k of particle i names wall partner[k]; history is the tangential state.
  PairList& walls() { return walls_; }
  const PairList& walls() const { return walls_; }
  // The touching candidates of the pair list (neighbor/near_list.hpp), kept by the force phase.
  NearPairs& near() { return near_; }
  const NearPairs& near() const { return near_; }
  double skin() const { return skin_; }
  double reach() const { return reach_; }
  const SearchRange& range() const { return range_; }
  std::int64_t rebuild_count() const { return rebuilds_; }

 private:
  void make_plan(int threads);
  void choose_blocks(const System& sys);
  HistoryArchive archive_pairs(const System& sys) const;
  HistoryArchive archive_walls(const System& sys) const;

  CellGrid grid_;
  CellBinning bins_;
  TraversalPlan plan_;
  GhostWaits ghost_waits_;
  std::array<TraversalPlan, 2> ghost_phases_;  // early, late; of plan_ and ghost_waits_ while valid
  bool ghost_phases_valid_ = false;
  PairList pairs_;
  PairList walls_;
  NearPairs near_;
  double skin_ = 0.0;
  double reach_ = 0.0;  // largest interaction gap + skin
  SearchRange range_;
  std::int64_t rebuilds_ = 0;
};

// Largest particle radius (m), 0 for an empty store.
double largest_radius(const ParticleStore& p);
// Smallest particle radius (m), +∞ for an empty store.
double smallest_radius(const ParticleStore& p);
// Edges (in cells, per axis) of the traversal blocks for this grid and search range, when the
// grains occupy the cells [lo, hi] (inclusive, per axis).
std::array<int, 3> traversal_block_edges(const CellGrid& grid, const SearchRange& range, const std::array<int, 3>& lo,
                                         const std::array<int, 3>& hi);

}  // namespace sable
