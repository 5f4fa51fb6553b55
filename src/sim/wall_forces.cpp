// The grain–wall phase: each grain's wall contacts, batched (sim/wall_batch.hpp) or one at a
// time; the walls' resultants as exact sums over threads and ranks. (Its 24 law instances once
// shared forces.cpp with the pair kernel's and changed which of them GCC vectorised; the lanes no
// longer depend on that, contact_lanes.hpp, but a phase per file keeps each unit's report short.)
#include <span>
#include <vector>

#include "sable/core/parallel.hpp"
#include "sable/sim/forces.hpp"
#include "sable/sim/pair_interaction.hpp"
#include "sable/sim/wall_batch.hpp"

namespace sable {

namespace {

// This thread's share of the grains (a static schedule: each grain writes only itself), their wall
// contacts one at a time; the walls' reactions go to this thread's exact sums.
template <class Law>
void walls_one_at_a_time(const Law& law, ParticleStore& p, PairList& list, const std::vector<Wall>& walls,
                         std::span<ExactSum3> force, std::span<ExactSum3> torque) {
  const long n = static_cast<long>(p.owned());
  const double dt = law.dt;
#pragma omp for schedule(static)
  for (long il = 0; il < n; ++il) {
    const auto i = static_cast<std::uint32_t>(il);
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const Wall& w = walls[list.partner[k]];
      const PairOutcome out = law.wall(p, i, w, list.state(k));
      if (!out.acting) continue;
      add_wall_contact_to_grain(p, i, w, force[list.partner[k]], torque[list.partner[k]], out.g.overlap(), out.g.normal,
                                out.force_on_i(), cross(out.g.normal, out.tangential), out.normal.damping * out.g.overlap_rate,
                                dot(out.tangential, out.g.tangential_velocity), dt);
    }
  }
}

// The same share in batches (sim/wall_batch.hpp), flushed before the thread's sums are read.
template <class Law>
void walls_batched(const Law& law, ParticleStore& p, PairList& list, const std::vector<Wall>& walls,
                   std::span<ExactSum3> force, std::span<ExactSum3> torque) {
  WallBatch<Law> batch(law, p, list, walls, force, torque);
  const long n = static_cast<long>(p.owned());
#pragma omp for schedule(static) nowait
  for (long il = 0; il < n; ++il) {
    const auto i = static_cast<std::uint32_t>(il);
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) batch.offer(i, k);
  }
  batch.flush();
}

}  // namespace

void compute_wall_forces(System& sys, NeighborSearch& nb, PairKernel kernel) {
  auto& p = sys.particles;
  PairList& list = nb.walls();
  const std::size_t nw = sys.walls.size();
  std::vector<ExactSum3> force(nw), torque(nw);
  const bool batched = kernel == PairKernel::batched || (kernel == PairKernel::automatic && kBatchContacts);
  with_interaction(sys.laws, sys.dt, [&](const auto& law) {
    const long n = static_cast<long>(p.owned());
#pragma omp parallel if (n >= static_cast<long>(kParallelParticles))
    {
      std::vector<ExactSum3> f_local(nw), t_local(nw);
      if (batched)
        walls_batched(law, p, list, sys.walls, f_local, t_local);
      else
        walls_one_at_a_time(law, p, list, sys.walls, f_local, t_local);
#pragma omp critical(sable_wall_sum)
      for (std::size_t w = 0; w < nw; ++w) {
        force[w].add(f_local[w]);
        torque[w].add(t_local[w]);
      }
    }
    return 0;
  });
  // Over all ranks, exactly: the load-controlled lid reads these.
  sys.comm.sum(std::span<ExactSum3>(force));
  sys.comm.sum(std::span<ExactSum3>(torque));
  for (std::size_t w = 0; w < nw; ++w) {
    sys.walls[w].force = force[w].value();
    sys.walls[w].torque = torque[w].value();
  }
}

}  // namespace sable
