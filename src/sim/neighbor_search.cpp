#include "sable/sim/neighbor_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

int traversal_block_edge(const CellGrid& grid, const SearchRange& range) {
  // The least edge that keeps 8 colors race-free is twice the write span (cell_grid.hpp). Blocks of
  // 4 cells stream better at 1e5 grains (+30 % on one core, docs/performance.md) but split a small
  // packing into too few pieces per color to balance two threads, so they are used only where a
  // color has 64 of them. The choice depends on the grid alone: the same on every rank and for any
  // thread count, as the summation order must be.
  const int needed = 2 * range.write_span();
  const int wide = std::max(needed, 4);
  const auto d = grid.dims();
  auto blocks = [&](int e) {
    return static_cast<long>((d[0] + e - 1) / e) * ((d[1] + e - 1) / e) * ((d[2] + e - 1) / e);
  };
  return blocks(wide) >= 64L * kColors ? wide : needed;
}

NeighborSearch::NeighborSearch(const System& sys, double skin) : skin_(skin) {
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
  grid_.set_block_edge(traversal_block_edge(grid_, range_));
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

void NeighborSearch::sort_owned(System& sys) const {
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
  plan_ = plan_traversal(bins_, static_cast<std::uint32_t>(all));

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
