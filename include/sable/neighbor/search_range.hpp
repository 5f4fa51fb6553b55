// Where a grain's possible partners are, on one fine cell grid that also serves wide size
// distributions. Cells are at least 2 small_radius + reach wide, so two "small" grains (radius ≤
// small_radius) in contact range are at most one cell apart and meet through the 13-cell half
// stencil. A larger grain searches the cube of span(r) cells to each side of its own cell, taking
// every small grain there and the larger ones of higher id; each pair is then listed exactly once,
// in the row of the larger grain. This is the multi-level idea of Ogarko & Luding (Comput. Phys.
// Commun. 183, 931 (2012)): the cell size follows the small grains instead of the largest, so a size
// ratio of 10 does not put hundreds of small grains in every cell (docs/ARCHITECTURE.md).
#pragma once

#include <algorithm>
#include <cmath>

namespace sable {

struct SearchRange {
  double reach = 0.0;           // largest interaction gap + skin (m)
  double small_radius = 0.0;    // grains up to this radius use the half stencil (m)
  double largest_radius = 0.0;  // over all ranks (m)
  double cell = 1.0;            // smallest edge of the grid's cells (m), ≥ 2 small_radius + reach

  // The farthest a large grain searches, in cells: beyond it the cells grow with the largest grain
  // (a size ratio above ~16), so that a rebuild never scans more than 17³ cells per large grain.
  static constexpr int kMaxSpan = 8;

  // Grains up to twice the smallest radius share the fine cells; a narrow distribution (the
  // study's 3.0 ± 0.1 mm) has no large grains at all and searches exactly as a one-size grid.
  static SearchRange for_sizes(double smallest, double largest, double reach) {
    SearchRange s;
    s.reach = reach;
    s.largest_radius = largest;
    // span(largest) = ⌈(2 R_max + reach) / cell⌉ ≤ kMaxSpan, with half a cell to spare for rounding
    const double for_span = 0.5 * ((2.0 * largest + reach) / (kMaxSpan - 0.5) - reach);
    s.small_radius = std::min(largest, std::max(2.0 * smallest, for_span));
    s.cell = 2.0 * s.small_radius + reach;
    return s;
  }
  // The cell edge the grid must reach at least.
  double min_cell() const { return 2.0 * small_radius + reach; }

  bool is_small(double r) const { return r <= small_radius; }
  // Cells to each side of its own that hold every possible partner of a grain of radius r.
  int span(double r) const {
    const double s = std::ceil((r + largest_radius + reach) / cell);
    return s < 1.0 ? 1 : static_cast<int>(s);
  }
  // How far a grain's pair row may reach: 1 when every grain is small.
  int write_span() const { return largest_radius <= small_radius ? 1 : span(largest_radius); }
};

}  // namespace sable
