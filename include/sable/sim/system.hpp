// The state of a simulation: particles, walls, materials, laws, clock, and the ranks it is
// shared among. Plain data; the parts that act on it (neighbor search, force kernels,
// integrator, halo exchange) are separate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sable/laws/law_registry.hpp"
#include "sable/parallel/comm.hpp"
#include "sable/particles/material.hpp"
#include "sable/particles/particle_store.hpp"
#include "sable/sim/deepest_overlap.hpp"
#include "sable/sim/guard_limits.hpp"
#include "sable/walls/wall.hpp"

namespace sable {

struct LawNames {
  std::string normal = "linear";
  std::string tangential = "regularized";
  std::string cohesion = "none";
};

struct System {
  ParticleStore particles;
  std::vector<Wall> walls;
  std::vector<Material> materials;
  PairTable<PairProperties> pair_properties;
  LawNames law_names;
  LawSet laws;

  Vec3 gravity;               // m/s²
  Vec3 domain_lo, domain_hi;  // m, the region particles may occupy
  double dt = 0.0;            // s
  double time = 0.0;          // s
  std::int64_t step = 0;
  GuardLimits guard;          // what the per-step check allows (sim/step_guard.hpp)
  // Whether the contacts book their works on the grains (dissipated_damping, work_tangential,
  // work_cohesion) for the energy balance. Off, a scene that reports no balance skips a quarter of
  // the per-contact stores to the grains (docs/performance.md, "Energy accounts on demand").
  bool energy_accounts = true;
  DeepestOverlap deepest_overlap;  // of the owned grains' contacts at the last force evaluation
  // The ranks sharing this system (each holds its own particles and ghosts; walls everywhere).
  Comm comm = Comm::world();

  // Rebuilds the laws' parameter tables after pair_properties changed (e.g. a stage's friction).
  void rebind_laws(const std::string& where = "interactions");
  int material_index(const std::string& name) const;  // −1 if unknown
  // Whether x lies in [domain_lo, domain_hi] (false for a NaN coordinate).
  bool in_domain(const Vec3& x) const {
    return x.x >= domain_lo.x && x.y >= domain_lo.y && x.z >= domain_lo.z && x.x <= domain_hi.x &&
           x.y <= domain_hi.y && x.z <= domain_hi.z;
  }
};

}  // namespace sable
