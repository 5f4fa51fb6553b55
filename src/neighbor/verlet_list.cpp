#include "sable/neighbor/verlet_list.hpp"

#include "sable/core/parallel.hpp"

#include <numeric>

namespace sable {

namespace {

// Calls f(j) for every candidate partner j of particle i (in cell c at coords cc): each pair of
// the list is a candidate of exactly one of its two grains.
template <class F>
void for_each_candidate(const CellGrid& grid, const CellBinning& bins, const ParticleStore& p,
                        const SearchRange& range, std::uint32_t i, int c, const std::array<int, 3>& cc, F&& f) {
  const double* r = p.radius.data();
  if (range.is_small(r[i])) {
    for (std::uint32_t j = i + 1; j < bins.end(c); ++j)
      if (range.is_small(r[j])) f(j);
    for (const auto& o : kHalfStencil) {
      const int x = cc[0] + o[0], y = cc[1] + o[1], z = cc[2] + o[2];
      if (!grid.contains(x, y, z)) continue;
      const int nc = grid.index(x, y, z);
      for (std::uint32_t j = bins.begin(nc); j < bins.end(nc); ++j)
        if (range.is_small(r[j])) f(j);
    }
    return;
  }
  // A large grain: the whole cube of its span; large partners by id, so that the pair's row does
  // not depend on the storage order (which differs between ranks).
  const int s = range.span(r[i]);
  const auto d = grid.dims();
  for (int z = std::max(0, cc[2] - s); z <= std::min(d[2] - 1, cc[2] + s); ++z)
    for (int y = std::max(0, cc[1] - s); y <= std::min(d[1] - 1, cc[1] + s); ++y)
      for (int x = std::max(0, cc[0] - s); x <= std::min(d[0] - 1, cc[0] + s); ++x) {
        const int nc = grid.index(x, y, z);
        for (std::uint32_t j = bins.begin(nc); j < bins.end(nc); ++j)
          if (range.is_small(r[j]) || p.id[j] > p.id[i]) f(j);
      }
}

}  // namespace

PairList build_pair_list(const CellGrid& grid, const CellBinning& bins, const ParticleStore& p,
                         std::size_t n, const SearchRange& range, int width, std::size_t n_owned) {
  PairList list;
  list.width = width;
  list.row_start.assign(n + 1, 0);
  const long n_cells = static_cast<long>(bins.cells.size());  // the non-empty ones
  const auto* x = p.position.data();
  const auto* r = p.radius.data();
  auto within = [&](std::uint32_t i, std::uint32_t j) {
    if (i >= n_owned && j >= n_owned) return false;
    const double cut = r[i] + r[j] + range.reach;
    return norm2(x[i] - x[j]) < cut * cut;
  };
  // Pass 1: count; pass 2: fill. Rows are written by their own particle only.
#pragma omp parallel for schedule(dynamic, 16) if (n >= kParallelParticles)
  for (long cl = 0; cl < n_cells; ++cl) {
    const int c = bins.cells[static_cast<std::size_t>(cl)];
    const auto cc = grid.coords_of(c);
    for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i) {
      std::uint32_t count = 0;
      for_each_candidate(grid, bins, p, range, i, c, cc, [&](std::uint32_t j) { count += within(i, j) ? 1u : 0u; });
      list.row_start[i + 1] = count;
    }
  }
  std::partial_sum(list.row_start.begin(), list.row_start.end(), list.row_start.begin());
  list.partner.resize(list.row_start[n]);
  list.history.assign(static_cast<std::size_t>(list.row_start[n]) * static_cast<std::size_t>(width), 0.0);
#pragma omp parallel for schedule(dynamic, 16) if (n >= kParallelParticles)
  for (long cl = 0; cl < n_cells; ++cl) {
    const int c = bins.cells[static_cast<std::size_t>(cl)];
    const auto cc = grid.coords_of(c);
    for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i) {
      std::uint32_t k = list.row_start[i];
      for_each_candidate(grid, bins, p, range, i, c, cc, [&](std::uint32_t j) {
        if (within(i, j)) list.partner[k++] = j;
      });
    }
  }
  return list;
}

}  // namespace sable
