// A polydisperse random cloud of grains sorted into cell order on a grid set up as the simulation
// sets it up, for the neighbor search's tests.
#pragma once

#include <algorithm>
#include <cstdint>

#include "sable/core/random.hpp"
#include "sable/neighbor/cell_binning.hpp"
#include "sable/neighbor/search_range.hpp"
#include "sable/particles/particle_store.hpp"

namespace sable::test {

struct Cloud {
  ParticleStore p;
  CellGrid grid;
  SearchRange range;
  CellBinning bins;
};

// n grains of radii uniform in [r_min, ratio r_min] in a cube of edge `box` (m); cells for the
// small grains, blocks twice the write span.
inline Cloud make_cloud(std::size_t n, double r_min, double ratio, double box, double reach, std::uint64_t seed) {
  Cloud c;
  RandomStream rng(seed);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = r_min * (1.0 + (ratio - 1.0) * rng.uniform());
    c.p.add(static_cast<std::int64_t>(k), 0, r, 1000.0, {rng.uniform(0, box), rng.uniform(0, box), rng.uniform(0, box)});
  }
  double lo = 1.0, hi = 0.0;
  for (const double r : c.p.radius) lo = std::min(lo, r), hi = std::max(hi, r);
  c.range = SearchRange::for_sizes(lo, hi, reach);
  c.grid = CellGrid({0, 0, 0}, {box, box, box}, c.range.min_cell());
  c.range.cell = c.grid.cell_size().x;
  c.grid.set_block_edge(2 * c.range.write_span());
  c.p.permute(cell_order(c.grid, c.p, n));
  c.bins = bin_sorted(c.grid, c.p, n);
  return c;
}

}  // namespace sable::test
