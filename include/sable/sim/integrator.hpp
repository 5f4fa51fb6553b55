// Velocity Verlet in kick–drift–kick form, for translation and rotation of spheres (no gyroscopic
// term for a sphere). Velocity-dependent forces (dashpots, friction) see the half-step velocity,
// as in LAMMPS' fix nve/sphere. Second order for smooth forces.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>

#include "sable/core/thread_team.hpp"
#include "sable/sim/step_guard.hpp"
#include "sable/sim/system.hpp"

namespace sable {

// What the drift pass saw of the owned grains it moved.
struct DriftPass {
  double drift2 = 0.0;  // largest |x − x_at_build|² (m²), for the neighbor search's rebuild check
  double speed2 = 0.0;  // largest |v|² (m²/s²) of the drift, for the near list (neighbor/near_list.hpp)
  GrainScan scan;       // the guard's per-grain checks (sim/step_guard.hpp) on the moved grains
  // What a pass over more grains saw: order-free, so any split of the grains gives the same.
  void merge(const DriftPass& o) {
    drift2 = std::max(drift2, o.drift2);
    speed2 = std::max(speed2, o.speed2);
    scan.first_fault = std::min(scan.first_fault, o.scan.first_fault);
  }
};
// One thread's part of a pass, a cache line from the others'; merged: what the whole pass saw.
struct alignas(64) DriftSlot {
  DriftPass seen;
};
inline DriftPass merged(std::span<const DriftSlot> slots) {
  DriftPass all;
  for (const DriftSlot& s : slots) all.merge(s.seen);
  return all;
}

// v += h F/m and ω += h T/I for every owned grain; walls under load control likewise. team: as
// for kick_drift.
void kick(System& sys, double h, ThreadTeam* team = nullptr);
// The same for the walls under load control only (the grains' half kick left to the next pass).
void kick_walls(System& sys, double h);
// kick(h), then x += dt v for grains, in one pass over them; walls follow their prescribed velocity
// (at mid-step) or their own velocity (their work is add_wall_half_step_work's). The same pass measures what the rebuild check and the
// guard read (travel2: GrainScan::travel2), instead of two more passes over the grains. A
// non-zero `pending` is the grains' half kick that the previous step left undone: each grain gets
// it first, with the same forces, so the two passes kick(pending) and kick_drift(h) become one
// with the same bits.
// shares: the traversal's shares of the particles (TraversalPlan::share_edge, one more entry than
// threads): thread t then moves the owned grains of [shares[t], shares[t + 1]), those whose
// resultants it zeroed and summed, still in its core's cache, and the pass keeps step with the
// traversal's balance of the threads. Empty, or not one share per thread: equal runs.
// team: the threads run on it when it is running (core/thread_team.hpp), else in a region.
DriftPass kick_drift(System& sys, double pending, double h, double dt, double stage_time, double travel2,
                     std::span<const std::uint32_t> shares = {}, ThreadTeam* team = nullptr);
// The grains' part of kick_drift on the owned grains of [first, last) whose flag in shared_flags
// (TraversalPlan::shared, one per particle) equals `shared`: what a thread of a traversal
// does with its share once their forces are final (ThreadTail), the next step's pass moved
// forward into this one's region. The same operations on each grain, so the same bits.
DriftPass kick_drift_share(ParticleStore& p, double pending, double h, double dt, double travel2, std::uint32_t first,
                           std::uint32_t last, std::span<const std::uint8_t> shared_flags, bool shared);
// The walls' part of kick_drift.
void kick_drift_walls(System& sys, double h, double dt, double stage_time);
// The work done on the grains by a wall over half a step, −(force of the grains on the wall) ·
// v_wall dt / 2: the trapezoid rule over a step takes one half with the force before the move and
// one with the force after, both with the wall's velocity during the step.
inline double half_step_work(const Vec3& force, const Vec3& velocity, double dt) { return 0.5 * dot(force, velocity) * dt; }
// That half for every wall, with its current force and velocity.
void add_wall_half_step_work(System& sys, double dt);

}  // namespace sable
