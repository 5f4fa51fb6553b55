#include "sable/neighbor/verlet_list.hpp"

#include "sable/core/parallel.hpp"

#include <numeric>

namespace sable {

namespace {

// Calls f(j) for every candidate partner j of particle i (in cell c at coords cc).
template <class F>
void for_each_candidate(const CellGrid& grid, const CellBinning& bins, std::uint32_t i, int c,
                        const std::array<int, 3>& cc, F&& f) {
  for (std::uint32_t j = i + 1; j < bins.end(c); ++j) f(j);
  for (const auto& o : kHalfStencil) {
    const int x = cc[0] + o[0], y = cc[1] + o[1], z = cc[2] + o[2];
    if (!grid.contains(x, y, z)) continue;
    const int nc = grid.index(x, y, z);
    for (std::uint32_t j = bins.begin(nc); j < bins.end(nc); ++j) f(j);
  }
}

}  // namespace

PairList build_pair_list(const CellGrid& grid, const CellBinning& bins, const ParticleStore& p,
                         std::size_t n, double reach, int width, std::size_t n_owned) {
  PairList list;
  list.width = width;
  list.row_start.assign(n + 1, 0);
  const long n_cells = static_cast<long>(grid.cells());
  const auto* x = p.position.data();
  const auto* r = p.radius.data();
  auto within = [&](std::uint32_t i, std::uint32_t j) {
    if (i >= n_owned && j >= n_owned) return false;
    const double cut = r[i] + r[j] + reach;
    return norm2(x[i] - x[j]) < cut * cut;
  };
  // Pass 1: count; pass 2: fill. Rows are written by their own particle only.
#pragma omp parallel for schedule(dynamic, 16) if (n >= kParallelParticles)
  for (long cl = 0; cl < n_cells; ++cl) {
    const int c = static_cast<int>(cl);
    const auto cc = grid.coords_of(c);
    for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i) {
      std::uint32_t count = 0;
      for_each_candidate(grid, bins, i, c, cc, [&](std::uint32_t j) { count += within(i, j) ? 1u : 0u; });
      list.row_start[i + 1] = count;
    }
  }
  std::partial_sum(list.row_start.begin(), list.row_start.end(), list.row_start.begin());
  list.partner.resize(list.row_start[n]);
  list.history.assign(static_cast<std::size_t>(list.row_start[n]) * static_cast<std::size_t>(width), 0.0);
#pragma omp parallel for schedule(dynamic, 16) if (n >= kParallelParticles)
  for (long cl = 0; cl < n_cells; ++cl) {
    const int c = static_cast<int>(cl);
    const auto cc = grid.coords_of(c);
    for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i) {
      std::uint32_t k = list.row_start[i];
      for_each_candidate(grid, bins, i, c, cc, [&](std::uint32_t j) {
        if (within(i, j)) list.partner[k++] = j;
      });
    }
  }
  return list;
}

}  // namespace sable
