#include "sable/neighbor/near_list.hpp"

#include "sable/core/parallel.hpp"

#include <numeric>

namespace sable {

NearList filter_near(const PairList& list, const ParticleStore& p, double margin) {
  NearList near;
  const std::size_t rows = list.row_start.size() - 1;
  near.row_start.assign(rows + 1, 0);
  const auto* x = p.position.data();
  const auto* r = p.radius.data();
  auto near_enough = [&](std::uint32_t i, std::uint32_t j) {
    const double cut = r[i] + r[j] + margin;
    return norm2(x[i] - x[j]) < cut * cut;
  };
  const long n = static_cast<long>(rows);
  // Pass 1: count; pass 2: fill. Rows are written by their own particle only.
#pragma omp parallel for schedule(static) if (n >= static_cast<long>(kParallelParticles))
  for (long il = 0; il < n; ++il) {
    const auto i = static_cast<std::uint32_t>(il);
    std::uint32_t count = 0;
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) count += near_enough(i, list.partner[k]) ? 1u : 0u;
    near.row_start[i + 1] = count;
  }
  std::partial_sum(near.row_start.begin(), near.row_start.end(), near.row_start.begin());
  near.entry.resize(near.row_start[rows]);
#pragma omp parallel for schedule(static) if (n >= static_cast<long>(kParallelParticles))
  for (long il = 0; il < n; ++il) {
    const auto i = static_cast<std::uint32_t>(il);
    std::uint32_t e = near.row_start[i];
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      if (!near_enough(i, list.partner[k])) continue;
      near.entry[e++] = k;
    }
  }
  return near;
}

}  // namespace sable
