// Particle data as one array per field (structure of arrays). Owned particles come first,
// ghosts (copies of particles owned by another rank) after them. Every field is declared once,
// in for_each_field, together with how ghosts carry it; sorting, resizing, snapshots and the
// MPI exchange all walk that one list.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "sable/core/vec3.hpp"

namespace sable {

// How a ghost copy of a particle keeps a field up to date.
enum class GhostCarry {
  every_step,      // changes every step and is read by pair forces (position, velocity)
  every_step_wet,  // the same, but read only by the laws that hold water (a bridge's share of a grain's water)
  on_rebuild,  // constant between neighbor rebuilds (radius, mass, id, material)
  never,       // owner-only state (forces, accumulated energies)
};

struct FieldInfo {
  std::string_view name;
  std::string_view unit;
  GhostCarry ghost;
  bool saved = true;  // part of the state a snapshot keeps (false: scratch of one force evaluation)
};

class ParticleStore {
 public:
  // Identity and constants of a grain.
  std::vector<std::int64_t> id;         // global id, stable for the whole run
  std::vector<std::int32_t> material;   // index into the scene's materials
  std::vector<double> radius;           // m
  std::vector<double> inv_mass;         // 1/kg
  std::vector<double> inv_inertia;      // 1/(kg m²), solid sphere I = 2/5 m R²
  // Kinematics.
  std::vector<Vec3> position;           // m
  std::vector<Vec3> velocity;           // m/s
  std::vector<Vec3> angular_velocity;   // rad/s
  // Resultants of the current step.
  std::vector<Vec3> force;              // N
  std::vector<Vec3> torque;             // N m
  // Position at the last neighbor rebuild (for the skin criterion).
  std::vector<Vec3> position_at_build;  // m
  // Energy bookkeeping, accumulated by the force loop; each pair credits half to each side.
  std::vector<double> dissipated_damping;  // J, work of the normal dashpots (≥ 0)
  std::vector<double> work_tangential;     // J, work of tangential forces done on the grains' relative motion (≤ 0 sums)
  std::vector<double> work_cohesion;       // J, work of cohesion forces
  // Water held by the grain (not in bridges), for wet samples. During a force evaluation `water`
  // is read only (new bridges are offered the water of the step's start) and the bridges' takes
  // and returns collect in `water_change`, added after the pair loop: the outcome then does not
  // depend on the order of a grain's pairs, which differs between ranks.
  std::vector<double> water;               // m³
  std::vector<double> water_change;        // m³, this step's
  std::vector<double> water_created;       // m³, cumulative: water a grain was asked for beyond what it held
  // Touching contacts of the grain at the last force evaluation (read by the stiff friction
  // scheme), and the count being made in the current one.
  std::vector<std::int32_t> contact_count;
  std::vector<std::int32_t> contact_count_next;

  // Every field with its description; the const overload visits the same list read-only.
  template <class F>
  void for_each_field(F&& f) const {
    const_cast<ParticleStore&>(*this).for_each_field([&](const FieldInfo& info, const auto& field) { f(info, field); });
  }
  template <class F>
  void for_each_field(F&& f) {
    f(FieldInfo{"id", "-", GhostCarry::on_rebuild}, id);
    f(FieldInfo{"material", "-", GhostCarry::on_rebuild}, material);
    f(FieldInfo{"radius", "m", GhostCarry::on_rebuild}, radius);
    f(FieldInfo{"inv_mass", "1/kg", GhostCarry::on_rebuild}, inv_mass);
    f(FieldInfo{"inv_inertia", "1/(kg m2)", GhostCarry::on_rebuild}, inv_inertia);
    f(FieldInfo{"position", "m", GhostCarry::every_step}, position);
    f(FieldInfo{"velocity", "m/s", GhostCarry::every_step}, velocity);
    f(FieldInfo{"angular_velocity", "rad/s", GhostCarry::every_step}, angular_velocity);
    f(FieldInfo{"force", "N", GhostCarry::never}, force);
    f(FieldInfo{"torque", "N m", GhostCarry::never}, torque);
    f(FieldInfo{"position_at_build", "m", GhostCarry::on_rebuild}, position_at_build);
    f(FieldInfo{"dissipated_damping", "J", GhostCarry::never}, dissipated_damping);
    f(FieldInfo{"work_tangential", "J", GhostCarry::never}, work_tangential);
    f(FieldInfo{"work_cohesion", "J", GhostCarry::never}, work_cohesion);
    f(FieldInfo{"water", "m3", GhostCarry::every_step_wet}, water);
    f(FieldInfo{"water_change", "m3", GhostCarry::never, false}, water_change);
    f(FieldInfo{"water_created", "m3", GhostCarry::never}, water_created);
    f(FieldInfo{"contact_count", "-", GhostCarry::every_step_wet}, contact_count);
    f(FieldInfo{"contact_count_next", "-", GhostCarry::never, false}, contact_count_next);
  }

  std::size_t size() const { return id.size(); }  // owned + ghosts
  std::size_t owned() const { return n_owned_; }
  std::size_t ghosts() const { return size() - n_owned_; }

  // Appends an owned particle (solid sphere); call before any ghosts are added.
  std::size_t add(std::int64_t gid, std::int32_t mat, double r, double density, const Vec3& x,
                  const Vec3& v = {}, const Vec3& w = {});
  void resize(std::size_t n);
  // Gives back the capacity beyond the size (a scene's grains are appended one by one, which leaves
  // up to twice the memory they need).
  void shrink_to_fit();
  // Reorders every field: new index k holds the particle that was at order[k].
  void permute(std::span<const std::uint32_t> order);
  void set_owned(std::size_t n) { n_owned_ = n; }

  bool is_owned(std::size_t i) const { return i < n_owned_; }
  // A pair present on two ranks is counted (in sums over contacts) by the owner of its grain of
  // smaller id: each pair once over all ranks.
  bool counts_pair(std::size_t i, std::size_t j) const { return is_owned(id[i] < id[j] ? i : j); }

  double mass(std::size_t i) const { return 1.0 / inv_mass[i]; }
  double inertia(std::size_t i) const { return 1.0 / inv_inertia[i]; }

 private:
  std::size_t n_owned_ = 0;
};

}  // namespace sable
