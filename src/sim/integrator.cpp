#include "sable/sim/integrator.hpp"

#include "sable/core/parallel.hpp"
#include "sable/core/thread_team.hpp"

#include <omp.h>

#include <algorithm>
#include <vector>

namespace sable {

namespace {

// A grain's resultants and inverse inertias, read once for the half kicks h that use them:
// v += (h/m) F and ω += (h/I) T, on values held in registers (storing the velocity between two
// kicks and loading it again made the fused pass 1.7× slower: the loads wait for the stores).
struct GrainKick {
  Vec3 f, t;
  double im, ii;
  GrainKick(const ParticleStore& p, long i) : f(p.force[i]), t(p.torque[i]), im(p.inv_mass[i]), ii(p.inv_inertia[i]) {}
  void apply(Vec3& v, Vec3& w, double h) const {
    v += (h * im) * f;
    w += (h * ii) * t;
  }
};

void drift_walls(System& sys, double dt, double stage_time) {
  for (auto& w : sys.walls) {
    if (const auto* prof = std::get_if<VelocityProfile>(&w.motion)) w.velocity = prof->at(stage_time + 0.5 * dt);
    w.displacement += dt * w.velocity;
  }
}

// One grain of the pass: the same operations as kick then drift, each velocity read once; what
// the pass measures added to `seen`.
template <bool Pending>
inline void drift_grain(ParticleStore& p, long i, double pending, double h, double dt, double travel2, DriftPass& seen) {
  const GrainKick kick(p, i);
  Vec3 v = p.velocity[i], w = p.angular_velocity[i];
  if constexpr (Pending) kick.apply(v, w, pending);
  kick.apply(v, w, h);
  p.velocity[i] = v;
  p.angular_velocity[i] = w;
  p.position[i] += dt * v;
  seen.speed2 = std::max(seen.speed2, norm2(v));
  seen.drift2 = std::max(seen.drift2, norm2(p.position[i] - p.position_at_build[i]));
  seen.scan.look(p, static_cast<std::size_t>(i), travel2);
}

// The pass of kick_drift; with Pending, each grain first gets the half kick `pending` that the
// previous step left to it (Simulation::advance).
template <bool Pending>
DriftPass kick_drift_grains(ParticleStore& p, double pending, double h, double dt, double travel2,
                            std::span<const std::uint32_t> shares, ThreadTeam* team) {
  const long n = static_cast<long>(p.owned());
  const int threads = n >= static_cast<long>(kParallelParticles) ? omp_get_max_threads() : 1;
  // Shares that do not cover the owned grains (a plan older than the particles) are not used.
  const bool by_shares = shares.size() == static_cast<std::size_t>(threads) + 1 && shares.front() == 0 &&
                         static_cast<long>(shares.back()) >= n;
  // Each thread's largest drift and speed and first fault (DriftPass::merge).
  std::vector<DriftSlot> slots(static_cast<std::size_t>(threads));
  fork(team, threads, [&](int t, int nt) {
    long first = n * t / nt, last = n * (t + 1) / nt;  // equal runs, as schedule(static) gives them
    if (by_shares && nt == threads) {
      first = std::min<long>(shares[static_cast<std::size_t>(t)], n);
      last = std::min<long>(shares[static_cast<std::size_t>(t) + 1], n);
    }
    DriftPass seen;
    for (long i = first; i < last; ++i) drift_grain<Pending>(p, i, pending, h, dt, travel2, seen);
    slots[static_cast<std::size_t>(t)].seen = seen;
  });
  return merged(slots);
}

// kick_drift_share's pass over the grains of [first, last) with the given flag.
template <bool Pending>
DriftPass drift_flagged(ParticleStore& p, double pending, double h, double dt, double travel2, std::uint32_t first,
                        std::uint32_t last, std::span<const std::uint8_t> flags, bool shared) {
  DriftPass seen;
  for (std::uint32_t i = first; i < last; ++i)
    if ((flags[i] != 0) == shared) drift_grain<Pending>(p, i, pending, h, dt, travel2, seen);
  return seen;
}

}  // namespace

void kick_walls(System& sys, double h) {
  for (auto& w : sys.walls) {
    if (const auto* lc = std::get_if<LoadControl>(&w.motion)) {
      // Along the axis only: external load + the grains' push − damping.
      const double along = lc->force + dot(w.force, lc->axis) - lc->damping * dot(w.velocity, lc->axis);
      w.velocity = (dot(w.velocity, lc->axis) + h * along / lc->mass) * lc->axis;
    }
  }
}

void kick(System& sys, double h, ThreadTeam* team) {
  auto& p = sys.particles;
  const long n = static_cast<long>(p.owned());
  fork(team, n >= static_cast<long>(kParallelParticles) ? omp_get_max_threads() : 1, [&](int t, int nt) {
    for (long i = n * t / nt; i < n * (t + 1) / nt; ++i) {  // equal runs, as schedule(static) gives them
      Vec3 v = p.velocity[i], w = p.angular_velocity[i];
      GrainKick(p, i).apply(v, w, h);
      p.velocity[i] = v;
      p.angular_velocity[i] = w;
    }
  });
  kick_walls(sys, h);
}

DriftPass kick_drift_share(ParticleStore& p, double pending, double h, double dt, double travel2, std::uint32_t first,
                           std::uint32_t last, std::span<const std::uint8_t> shared_flags, bool shared) {
  last = std::min<std::uint32_t>(last, static_cast<std::uint32_t>(p.owned()));
  return pending != 0.0 ? drift_flagged<true>(p, pending, h, dt, travel2, first, last, shared_flags, shared)
                        : drift_flagged<false>(p, 0.0, h, dt, travel2, first, last, shared_flags, shared);
}

void kick_drift_walls(System& sys, double h, double dt, double stage_time) {
  kick_walls(sys, h);
  drift_walls(sys, dt, stage_time);
}

DriftPass kick_drift(System& sys, double pending, double h, double dt, double stage_time, double travel2,
                     std::span<const std::uint32_t> shares, ThreadTeam* team) {
  const DriftPass pass = pending != 0.0 ? kick_drift_grains<true>(sys.particles, pending, h, dt, travel2, shares, team)
                                        : kick_drift_grains<false>(sys.particles, 0.0, h, dt, travel2, shares, team);
  kick_drift_walls(sys, h, dt, stage_time);
  return pass;
}

}  // namespace sable

namespace sable {

void add_wall_half_step_work(System& sys, double dt) {
  for (auto& w : sys.walls) w.work -= half_step_work(w.force, w.velocity, dt);
}

}  // namespace sable
