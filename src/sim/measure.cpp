#include "sable/sim/measure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <omp.h>

#include "sable/core/exact_sum.hpp"
#include "sable/core/parallel.hpp"
#include "sable/sim/contact_probe.hpp"

namespace sable {

double ContactStats::coordination() const {
  return grains > 0 ? 2.0 * static_cast<double>(pair_contacts) / static_cast<double>(grains) : 0.0;
}

namespace {

// One thread's share of the figures: exact sums, counts and maxima, which add up to the same bits
// in any grouping (so for any thread count).
struct Partial {
  ExactSum kt, kr, pot, damp, tang, coh, elastic, tangential_elastic, fn_sum;
  double vmax2 = 0.0;
  double rate = 0.0;  // 1/s², largest k/m of a contact on one of its grains
  std::int32_t z_max = 0;
  std::int64_t pair_contacts = 0, wall_contacts = 0, cohesive_pairs = 0;
  double max_overlap_ratio = 0.0, max_cohesion_force = 0.0;

  void add(const Partial& o) {
    kt.add(o.kt), kr.add(o.kr), pot.add(o.pot), damp.add(o.damp), tang.add(o.tang), coh.add(o.coh);
    elastic.add(o.elastic), tangential_elastic.add(o.tangential_elastic), fn_sum.add(o.fn_sum);
    vmax2 = std::max(vmax2, o.vmax2);
    rate = std::max(rate, o.rate);
    z_max = std::max(z_max, o.z_max);
    pair_contacts += o.pair_contacts;
    wall_contacts += o.wall_contacts;
    cohesive_pairs += o.cohesive_pairs;
    max_overlap_ratio = std::max(max_overlap_ratio, o.max_overlap_ratio);
    max_cohesion_force = std::max(max_cohesion_force, o.max_cohesion_force);
  }
};

// The owned grains [first, last) and the contacts in list rows [row_first, row_last).
void measure_share(const System& sys, const NeighborSearch& nb, std::uint32_t first, std::uint32_t last,
                   std::uint32_t row_first, std::uint32_t row_last, Partial& m) {
  const auto& p = sys.particles;
  for (std::size_t i = first; i < last; ++i) {
    const double mass = p.mass(i);
    m.kt.add(0.5 * mass * norm2(p.velocity[i]));
    m.kr.add(0.5 * p.inertia(i) * norm2(p.angular_velocity[i]));
    m.pot.add(-mass * dot(sys.gravity, p.position[i]));
    m.damp.add(p.dissipated_damping[i]);
    m.tang.add(p.work_tangential[i]);
    m.coh.add(p.work_cohesion[i]);
    m.vmax2 = std::max(m.vmax2, norm2(p.velocity[i]));
    m.z_max = std::max(m.z_max, p.contact_count[i]);
  }
  auto add_rate = [&](std::size_t i, const PairOutcome& o) {
    m.rate = std::max({m.rate, o.kn * p.inv_mass[i], o.kt * p.radius[i] * p.radius[i] * p.inv_inertia[i]});
  };
  for_each_contact_in_rows(sys, nb, row_first, row_last, [&](const ContactView& v) {
    const PairOutcome& o = *v.outcome;
    m.elastic.add(v.elastic_energy);
    m.tangential_elastic.add(v.tangential_elastic_energy);
    if (o.cohesion > 0.0 && !v.is_wall) {
      ++m.cohesive_pairs;
      m.max_cohesion_force = std::max(m.max_cohesion_force, o.cohesion);
    }
    if (!o.g.touching()) return;
    add_rate(v.i, o);
    if (!v.is_wall) add_rate(v.j, o);
    m.max_overlap_ratio = std::max(m.max_overlap_ratio, o.g.overlap() / o.g.r_eff);
    if (v.is_wall) {
      ++m.wall_contacts;
    } else {
      ++m.pair_contacts;
      m.fn_sum.add(o.normal_force());
    }
  });
}

}  // namespace

Measurement measure(const System& sys, const NeighborSearch& nb) {
  Measurement m;
  const auto& p = sys.particles;
  // Threaded over the grains and the list rows, each thread on a share of both; the shares' sums
  // are exact, so the figures do not depend on the thread count.
  const auto owned = static_cast<std::uint32_t>(p.owned());
  const std::uint32_t rows = contact_rows(nb);
  const bool threaded = owned >= kParallelParticles && omp_get_max_threads() > 1;
  std::vector<Partial> shares(threaded ? static_cast<std::size_t>(omp_get_max_threads()) : 1);
#pragma omp parallel if (threaded)
  {
    const auto t = static_cast<std::uint64_t>(omp_get_thread_num());
    const auto n = static_cast<std::uint64_t>(omp_get_num_threads());
    auto edge = [&](std::uint64_t total, std::uint64_t k) { return static_cast<std::uint32_t>(total * k / n); };
    Partial mine;  // on this thread's stack: the threads' shares do not share cache lines
    measure_share(sys, nb, edge(owned, t), edge(owned, t + 1), edge(rows, t), edge(rows, t + 1), mine);
    shares[t] = mine;
  }
  Partial all;
  for (const Partial& share : shares) all.add(share);
  // Over all ranks: exact sums, integer counts, maxima.
  ExactSum sums[] = {all.kt, all.kr, all.pot, all.damp, all.tang, all.coh, all.elastic, all.tangential_elastic, all.fn_sum};
  sys.comm.sum(std::span<ExactSum>(sums));
  const auto& [kt, kr, pot, damp, tang, coh, elastic, tangential_elastic, fn_sum] = sums;
  ExactSum walls;
  for (const auto& w : sys.walls) walls.add(w.work);
  ContactStats& c = m.contacts;
  std::int64_t counts[] = {static_cast<std::int64_t>(owned), all.pair_contacts, all.wall_contacts, all.cohesive_pairs};
  sys.comm.sum(std::span<std::int64_t>(counts));
  c.grains = counts[0], c.pair_contacts = counts[1], c.wall_contacts = counts[2], c.cohesive_pairs = counts[3];
  c.max_overlap_ratio = sys.comm.max(all.max_overlap_ratio);
  c.max_cohesion_force = sys.comm.max(all.max_cohesion_force);
  const double rate = sys.comm.max(all.rate);
  const auto z_max = static_cast<std::int32_t>(sys.comm.max(static_cast<std::int64_t>(all.z_max)));
  if (rate > 0.0 && z_max > 0) c.packing_step = 2.0 / std::sqrt(2.0 * z_max * rate);
  const double vmax2 = sys.comm.max(all.vmax2);
  if (c.pair_contacts > 0) c.mean_normal_force = fn_sum.value() / static_cast<double>(c.pair_contacts);

  EnergyTerms& e = m.energy;
  e.kinetic_translational = kt.value();
  e.kinetic_rotational = kr.value();
  e.gravity_potential = pot.value();
  e.elastic = elastic.value();
  e.dissipated_damping = damp.value();
  e.dissipated_friction = -tang.value() - tangential_elastic.value();
  e.work_cohesion = coh.value();
  e.work_walls = walls.value();
  if (!sys.energy_accounts) {  // not booked by the contacts: unknown, not zero
    e.dissipated_damping = e.dissipated_friction = e.work_cohesion = std::numeric_limits<double>::quiet_NaN();
  }
  m.max_speed = std::sqrt(vmax2);
  return m;
}

}  // namespace sable
