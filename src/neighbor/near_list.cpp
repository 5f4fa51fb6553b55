#include "sable/neighbor/near_list.hpp"

#include "sable/core/parallel.hpp"

#include <omp.h>

#include <numeric>
#include <utility>

namespace sable {

NearList filter_near(const PairList& list, const ParticleStore& p, double margin, ThreadTeam* team) {
  NearList near;
  const std::size_t rows = list.row_start.size() - 1;
  near.row_start.assign(rows + 1, 0);
  const auto* x = p.position.data();
  const auto* r = p.radius.data();
  auto near_enough = [&](std::uint32_t i, std::uint32_t j) {
    const double cut = r[i] + r[j] + margin;
    return norm2(x[i] - x[j]) < cut * cut;
  };
  const auto n = static_cast<std::uint64_t>(rows);
  const int threads = rows >= kParallelParticles ? omp_get_max_threads() : 1;
  // Equal runs of rows, as schedule(static) gives them; rows are written by their own particle only.
  auto rows_of = [n](int t, int nt) {
    return std::pair{static_cast<std::uint32_t>(n * static_cast<std::uint64_t>(t) / static_cast<std::uint64_t>(nt)),
                     static_cast<std::uint32_t>(n * static_cast<std::uint64_t>(t + 1) / static_cast<std::uint64_t>(nt))};
  };
  // Pass 1: count; pass 2: fill.
  fork(team, threads, [&](int t, int nt) {
    const auto [first, last] = rows_of(t, nt);
    for (std::uint32_t i = first; i < last; ++i) {
      std::uint32_t count = 0;
      for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) count += near_enough(i, list.partner[k]) ? 1u : 0u;
      near.row_start[i + 1] = count;
    }
  });
  std::partial_sum(near.row_start.begin(), near.row_start.end(), near.row_start.begin());
  near.entry.resize(near.row_start[rows]);
  fork(team, threads, [&](int t, int nt) {
    const auto [first, last] = rows_of(t, nt);
    for (std::uint32_t i = first; i < last; ++i) {
      std::uint32_t e = near.row_start[i];
      for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
        if (!near_enough(i, list.partner[k])) continue;
        near.entry[e++] = k;
      }
    }
  });
  return near;
}

}  // namespace sable
