#include "sable/neighbor/cell_grid.hpp"

#include <algorithm>
#include <cmath>

namespace sable {

namespace {
int cells_along(double length, double min_cell) {
  // Cap the count so that a tiny cutoff in a huge domain cannot exhaust memory.
  int n = static_cast<int>(std::clamp(std::floor(length / min_cell), 1.0, 2048.0));
  // length / n must not round below min_cell: the search relies on cells at least that wide.
  while (n > 1 && length / n < min_cell) --n;
  return n;
}
}  // namespace

CellGrid::CellGrid(const Vec3& lo, const Vec3& hi, double min_cell, std::size_t max_cells) : lo_(lo) {
  const Vec3 len = hi - lo;
  for (double cell = min_cell;; cell *= 1.1) {
    nx_ = cells_along(len.x, cell);
    ny_ = cells_along(len.y, cell);
    nz_ = cells_along(len.z, cell);
    if (cells() <= std::max<std::size_t>(max_cells, 1)) break;
  }
  size_ = {len.x / nx_, len.y / ny_, len.z / nz_};
}

std::array<int, 3> CellGrid::coords(const Vec3& x) const {
  auto one = [](double v, double lo, double h, int n) {
    const double f = std::floor((v - lo) / h);
    if (!(f >= 0.0)) return 0;  // also catches NaN
    return f >= n - 1 ? n - 1 : static_cast<int>(f);
  };
  return {one(x.x, lo_.x, size_.x, nx_), one(x.y, lo_.y, size_.y, ny_), one(x.z, lo_.z, size_.z, nz_)};
}

}  // namespace sable
