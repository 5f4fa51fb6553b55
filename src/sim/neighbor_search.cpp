#include "sable/sim/neighbor_search.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>

#include "sable/neighbor/contact_history.hpp"
#include "sable/sim/step_guard.hpp"

namespace sable {

double largest_radius(const ParticleStore& p) {
  double r = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) r = std::max(r, p.radius[i]);
  return r;
}

double smallest_radius(const ParticleStore& p) {
  double r = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) r = std::min(r, p.radius[i]);
  return r;
}

std::array<int, 3> traversal_block_edges(const CellGrid& grid, const SearchRange& range, const std::array<int, 3>& lo,
                                         const std::array<int, 3>& hi) {
  // The least edge that keeps 8 colors race-free is twice the write span (cell_grid.hpp). Longer
  // blocks stream better: a color's blocks reread the cells their rows reach beyond their faces, a
  // share that shrinks as the edges grow (108 000 grains on one core: cubes of 2 cells 4.2e6, 4
  // 6.0e6, 8 7.5e6 particle-steps/s, docs/performance.md), and an axis along which the grains' box
  // is one block leaves half the colors empty, whose passes and barriers are skipped (3600 beads
  // on two threads: 2 × 2 × 8 cells 1.40e7 against cubes of 2 1.29e7). But each color must keep
  // enough blocks for the threads to share. So, from the least edge, the edge along which the box
  // has the fewest blocks is doubled while every color with blocks in the box keeps at least
  // kBlocksPerColor there. Edges stop at kLongestEdge cells (blocks do not depend on the rank
  // count, so a rank's share of a large grid must still hold many), except to take the box's whole
  // extent along an axis up to twice that (a settled layer's height).
  constexpr long kBlocksPerColor = 16;
  constexpr int kLongestEdge = 8;
  const int needed = 2 * range.write_span();
  const int longest = std::max(needed, kLongestEdge);
  const auto d = grid.dims();
  auto blocks_along = [&](const std::array<int, 3>& e, int a) { return static_cast<long>(hi[a] / e[a] - lo[a] / e[a] + 1); };
  auto fewest_per_color = [&](const std::array<int, 3>& e) {
    long fewest = -1;
    for (int color = 0; color < kColors; ++color) {
      long n = 1;
      for (int a = 0; a < 3; ++a) {
        const long first = lo[a] / e[a], last = hi[a] / e[a];
        const long odd = (last + 1) / 2 - first / 2;  // odd block indices in [first, last]
        n *= (color >> a) & 1 ? odd : last - first + 1 - odd;
      }
      if (n > 0 && (fewest < 0 || n < fewest)) fewest = n;
    }
    return fewest;
  };
  std::array<int, 3> e{needed, needed, needed};
  for (;;) {
    int best = -1;
    for (int a = 0; a < 3; ++a) {
      if (e[a] >= d[a] || blocks_along(e, a) == 1) continue;  // one block already
      std::array<int, 3> wider = e;
      wider[a] *= 2;
      const bool whole_box = blocks_along(wider, a) == 1 && wider[a] <= 2 * longest;
      if ((wider[a] > longest && !whole_box) || fewest_per_color(wider) < kBlocksPerColor) continue;
      if (best < 0 || blocks_along(e, a) < blocks_along(e, best) ||
          (blocks_along(e, a) == blocks_along(e, best) && e[a] < e[best]))
        best = a;
    }
    if (best < 0) return e;
    e[best] *= 2;
  }
}

NeighborSearch::NeighborSearch(const System& sys, double skin)
    : near_(kNearMarginLeast * skin, kNearMarginMost * skin), skin_(skin) {
  reach_ = sys.laws.cohesion_range() + skin;
  const double r_max = sys.comm.max(largest_radius(sys.particles));
  const double r_min = -sys.comm.max(-smallest_radius(sys.particles));
  range_ = SearchRange::for_sizes(std::isfinite(r_min) ? r_min : 0.0, r_max, reach_);
  // Up to 8 cells per grain (and 4096 in any case): dense packings have 3–4 grains per cell.
  const auto grains = static_cast<std::size_t>(sys.comm.sum(static_cast<std::int64_t>(sys.particles.owned())));
  const std::size_t max_cells = std::max<std::size_t>(4096, 8 * grains);
  const double cell = range_.min_cell();
  grid_ = CellGrid(sys.domain_lo, sys.domain_hi, cell > 0.0 ? cell : 1.0, max_cells);
  const Vec3 h = grid_.cell_size();
  range_.cell = std::min({h.x, h.y, h.z});
  pairs_.width = sys.laws.pair_history_width();
  walls_.width = sys.laws.wall_history_width();
  pairs_.row_start.assign(1, 0);
  walls_.row_start.assign(1, 0);
}

bool NeighborSearch::rebuild_due(const System& sys, double drift2) const {
  const double limit2 = 0.25 * skin_ * skin_;
  if (pairs_.row_start.size() != sys.particles.size() + 1 || drift2 > limit2) return true;
  for (const auto& w : sys.walls)
    if (norm2(w.displacement - w.shift_at_build) > limit2) return true;
  return false;
}

HistoryArchives NeighborSearch::archive(const System& sys) const { return {archive_pairs(sys), archive_walls(sys)}; }

HistoryArchive NeighborSearch::archive_pairs(const System& sys) const {
  HistoryArchive a(pairs_.width);
  for_each_active_pair(sys, pairs_, [&](std::uint32_t, std::uint32_t, std::int64_t ia, std::int64_t ib, const double* state) {
    a.add({ia, ib}, state);
  });
  a.sort();
  return a;
}

HistoryArchive NeighborSearch::archive_walls(const System& sys) const {
  HistoryArchive a(walls_.width);
  if (walls_.width == 0) return a;
  const auto& p = sys.particles;
  for (std::uint32_t i = 0; i + 1 < walls_.row_start.size(); ++i)
    for (std::uint32_t k = walls_.row_start[i]; k < walls_.row_start[i + 1]; ++k)
      if (is_active(walls_.state(k), walls_.width)) a.add({p.id[i], walls_.partner[k]}, walls_.state(k));
  a.sort();
  return a;
}

void NeighborSearch::rebuild(System& sys) {
  check_containment(sys);
  const HistoryArchives history = archive(sys);
  sys.particles.resize(sys.particles.owned());
  sort_owned(sys);
  build_lists(sys, history);
}

void NeighborSearch::make_plan(int threads) {
  plan_ = plan_traversal(bins_, pairs_, walls_, plan_.particles, threads);
  plan_.patience = waiting_patience(plan_.threads);
  ghost_phases_valid_ = false;
}

const TraversalPlan& NeighborSearch::ghost_phase(bool late) {
  if (!ghost_phases_valid_) {
    ghost_phases_ = {ghost_phase_plan(plan_, ghost_waits_, false), ghost_phase_plan(plan_, ghost_waits_, true)};
    ghost_phases_valid_ = true;
  }
  return ghost_phases_[late ? 1 : 0];
}

const TraversalPlan& NeighborSearch::plan(int threads) {
  if (plan_.threads != threads) make_plan(threads);
  return plan_;
}

void NeighborSearch::choose_blocks(const System& sys) {
  // The box of cells holding grains, over all ranks (the same blocks everywhere). Chosen at each
  // rebuild from the positions the lists are built at, so a restart, which rebuilds at those,
  // chooses the blocks the run it continues had.
  const auto& p = sys.particles;
  const auto d = grid_.dims();
  // −lo and hi per axis, so that one element-wise maximum gives both ends.
  std::array<std::int64_t, 6> ends{-std::int64_t{d[0]}, -std::int64_t{d[1]}, -std::int64_t{d[2]}, -1, -1, -1};
  for (std::size_t i = 0; i < p.owned(); ++i) {
    const auto c = grid_.coords(p.position[i]);
    for (int a = 0; a < 3; ++a) ends[a] = std::max<std::int64_t>(ends[a], -c[a]), ends[3 + a] = std::max<std::int64_t>(ends[3 + a], c[a]);
  }
  sys.comm.max(std::span<std::int64_t>(ends));
  std::array<int, 3> box_lo{}, box_hi{};
  for (int a = 0; a < 3; ++a) box_lo[a] = static_cast<int>(-ends[a]), box_hi[a] = static_cast<int>(ends[3 + a]);
  if (box_hi[0] < box_lo[0]) return;  // no grains anywhere
  grid_.set_block_edges(traversal_block_edges(grid_, range_, box_lo, box_hi));
}

void NeighborSearch::sort_owned(System& sys) {
  choose_blocks(sys);
  auto& p = sys.particles;
  std::vector<std::uint32_t> order = cell_order(grid_, p, 0, p.owned());
  for (std::size_t g = p.owned(); g < p.size(); ++g) order.push_back(static_cast<std::uint32_t>(g));
  p.permute(order);
}

void NeighborSearch::build_lists(System& sys, const HistoryArchives& history, bool keep_build_positions) {
  auto& p = sys.particles;
  const HistoryArchive& old_pairs = history.pairs;
  const HistoryArchive& old_walls = history.walls;
  const std::size_t n = p.owned();
  const std::size_t all = p.size();
  bins_ = bin_sorted(grid_, p, all);
  pairs_ = build_pair_list(grid_, bins_, p, all, range_, pairs_.width, n);
  near_.invalidate();

  // Wall candidates: every wall whose gap is below the skin.
  walls_.row_start.assign(n + 1, 0);
  walls_.partner.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t w = 0; w < sys.walls.size(); ++w) {
      const auto c = wall_contact(sys.walls[w].shape, sys.walls[w].displacement, p.position[i], p.radius[i]);
      if (c.active && c.gap < skin_) walls_.partner.push_back(w);
    }
    walls_.row_start[i + 1] = static_cast<std::uint32_t>(walls_.partner.size());
  }
  walls_.history.assign(walls_.partner.size() * static_cast<std::size_t>(walls_.width), 0.0);
  plan_.particles = static_cast<std::uint32_t>(all);
  make_plan(omp_get_max_threads());
  ghost_waits_ = plan_ghost_waits(bins_, pairs_, static_cast<std::uint32_t>(all), static_cast<std::uint32_t>(n));
  ghost_phases_valid_ = false;

  if (old_pairs.size() > 0) {
    for (std::uint32_t i = 0; i < all; ++i) {
      for (std::uint32_t k = pairs_.row_start[i]; k < pairs_.row_start[i + 1]; ++k) {
        const std::uint32_t j = pairs_.partner[k];
        const double* s = old_pairs.find({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
        if (s == nullptr) continue;
        std::copy_n(s, pairs_.width, pairs_.state(k));
        if (p.id[i] > p.id[j]) sys.laws.flip_pair_state(pairs_.state(k));
      }
    }
  }
  if (old_walls.size() > 0) {
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t k = walls_.row_start[i]; k < walls_.row_start[i + 1]; ++k)
        if (const double* s = old_walls.find({p.id[i], walls_.partner[k]})) std::copy_n(s, walls_.width, walls_.state(k));
  }

  ++rebuilds_;
  if (keep_build_positions) return;
  for (std::size_t i = 0; i < n; ++i) p.position_at_build[i] = p.position[i];
  for (auto& w : sys.walls) w.shift_at_build = w.displacement;
}

}  // namespace sable
