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

#include "sable/core/step_fields.hpp"
#include "sable/core/vec3.hpp"

namespace sable {

// How a ghost copy of a particle keeps a field up to date.
enum class GhostCarry {
  every_step,  // changes every step: carried each step when a law of the scene reads it of a partner
  on_rebuild,  // constant between neighbor rebuilds (radius, mass, id, material)
  never,       // owner-only state (forces, accumulated energies)
};

struct FieldInfo {
  std::string_view name;
  std::string_view unit;
  GhostCarry ghost;
  StepField step{};   // every_step fields: which one
  bool saved = true;  // part of the state a snapshot keeps (false: scratch of one force evaluation)

  static constexpr FieldInfo each_step(std::string_view name, std::string_view unit, StepField f) {
    return {name, unit, GhostCarry::every_step, f};
  }
  static constexpr FieldInfo constant(std::string_view name, std::string_view unit) {
    return {name, unit, GhostCarry::on_rebuild};
  }
  static constexpr FieldInfo owner_only(std::string_view name, std::string_view unit, bool saved = true) {
    return {name, unit, GhostCarry::never, {}, saved};
  }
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
    f(FieldInfo::constant("id", "-"), id);
    f(FieldInfo::constant("material", "-"), material);
    f(FieldInfo::constant("radius", "m"), radius);
    f(FieldInfo::constant("inv_mass", "1/kg"), inv_mass);
    f(FieldInfo::constant("inv_inertia", "1/(kg m2)"), inv_inertia);
    f(FieldInfo::each_step("position", "m", StepField::position), position);
    f(FieldInfo::each_step("velocity", "m/s", StepField::velocity), velocity);
    f(FieldInfo::each_step("angular_velocity", "rad/s", StepField::angular_velocity), angular_velocity);
    f(FieldInfo::owner_only("force", "N"), force);
    f(FieldInfo::owner_only("torque", "N m"), torque);
    f(FieldInfo::constant("position_at_build", "m"), position_at_build);
    f(FieldInfo::owner_only("dissipated_damping", "J"), dissipated_damping);
    f(FieldInfo::owner_only("work_tangential", "J"), work_tangential);
    f(FieldInfo::owner_only("work_cohesion", "J"), work_cohesion);
    f(FieldInfo::each_step("water", "m3", StepField::water), water);
    f(FieldInfo::owner_only("water_change", "m3", false), water_change);
    f(FieldInfo::owner_only("water_created", "m3"), water_created);
    f(FieldInfo::each_step("contact_count", "-", StepField::contact_count), contact_count);
    f(FieldInfo::owner_only("contact_count_next", "-", false), contact_count_next);
  }

  std::size_t size() const { return id.size(); }  // owned + ghosts
  // Bytes a grain takes in the store: one element of every field.
  static std::size_t bytes_per_grain();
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
