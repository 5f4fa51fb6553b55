// One contact between two grains, or a grain and a wall, evaluated with a given combination of
// laws. This is the only place where the laws are combined; the force loop applies the outcome,
// the probes (measurements, snapshots) read it on a copy of the history.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "sable/core/exact_sum.hpp"
#include "sable/laws/law_registry.hpp"
#include "sable/particles/particle_store.hpp"
#include "sable/sim/deepest_overlap.hpp"
#include "sable/walls/wall.hpp"

namespace sable {

struct PairOutcome {
  bool acting = false;    // any force at all
  ContactGeometry g;
  NormalForce normal;     // repulsive (N)
  double cohesion = 0.0;  // attraction magnitude (N)
  double kt = 0.0;        // tangential stiffness the normal law implies (N/m)
  double kn = 0.0;        // normal contact stiffness dF/dδ (N/m); set by the probes only (contact_probe.hpp)
  Vec3 tangential;        // on body i (N)

  double normal_force() const { return normal.total() - cohesion; }  // along g.normal, on i
  Vec3 force_on_i() const { return normal_force() * g.normal + tangential; }
};

// The number of contacts a grain had at the last force evaluation, at least 1.
inline double contact_share(const ParticleStore& p, std::uint32_t i) {
  return p.contact_count[i] > 1 ? static_cast<double>(p.contact_count[i]) : 1.0;
}

// The normal and tangential forces of a touching contact, and the tangential stiffness used.
struct ContactForces {
  NormalForce normal;
  Vec3 tangential;
  double kt = 0.0;
};

// Geometry and kinematics of grains i and j from their relative position d = x_i − x_j
// (dist2 = |d|²), relative velocity v = v_i − v_j and spin = R_i ω_i + R_j ω_j; 1/m_t and the water
// offered are the caller's (not every law reads them).
inline void grain_geometry(ContactGeometry& g, const Vec3& d, double dist2, const Vec3& v, const Vec3& spin,
                           double ri, double rj, double imi, double imj) {
  const double rsum = ri + rj;
  const double dist = std::sqrt(dist2);
  // Coincident centres have no normal: take +z so that the result is finite and deterministic.
  g.normal = dist > 0.0 ? (1.0 / dist) * d : Vec3{0.0, 0.0, 1.0};
  g.gap = dist - rsum;
  g.r_eff = ri * rj / rsum;
  g.r_small = ri < rj ? ri : rj;
  g.r_large = ri < rj ? rj : ri;
  g.m_eff = 1.0 / (imi + imj);
  const double vn = dot(v, g.normal);
  g.overlap_rate = -vn;
  // Contact point velocities: v_i + ω_i × (−R_i n) and v_j + ω_j × (R_j n).
  g.tangential_velocity = v - vn * g.normal - cross(spin, g.normal);
}

// Geometry and kinematics of a grain (radius r, 1/m = im) touching a wall (infinite mass and radius)
// with normal n and gap from wall_contact; v = v_i − v_wall, spin = R_i ω_i.
inline void wall_geometry(ContactGeometry& g, const Vec3& n, double gap, const Vec3& v, const Vec3& spin, double r,
                          double im) {
  g.normal = n;
  g.gap = gap;
  g.r_eff = r;
  g.r_small = r;
  g.r_large = r;
  g.m_eff = 1.0 / im;
  const double vn = dot(v, g.normal);
  g.overlap_rate = -vn;
  g.tangential_velocity = v - vn * g.normal - cross(spin, g.normal);
}

// Each body's mobility weighted by its number of contacts: the stiff friction scheme then shares a
// grain's slip correction among its contacts (docs/physics.md).
inline double tangential_mobility(const ParticleStore& p, std::uint32_t i) {
  return contact_share(p, i) * (p.inv_mass[i] + p.radius[i] * p.radius[i] * p.inv_inertia[i]);
}

// Adds one grain pair's outcome to its grains, in the order every kernel keeps (same bits): the
// contact count (and the overlap to the thread's deepest) when touching, the force f on i (−f on j), the torque −R t on
// each with t = n × F_t, and, if the scene keeps energy accounts, the works over a step of the
// normal dashpot and of the tangential force (their powers times dt/2), half to each grain.
[[gnu::always_inline]] inline void add_pair_to_grains(ParticleStore& p, DeepestOverlap& deepest, std::uint32_t i,
                                                      std::uint32_t j, bool touching, double overlap, const Vec3& f,
                                                      const Vec3& t, double damping_power, double tangential_power,
                                                      double half_dt, bool energy) {
  if (touching) {
    ++p.contact_count_next[i];
    ++p.contact_count_next[j];
    deepest.offer(p, i, overlap);
    deepest.offer(p, j, overlap);
  }
  p.force[i] += f;
  p.force[j] -= f;
  p.torque[i] -= p.radius[i] * t;
  p.torque[j] -= p.radius[j] * t;
  if (!energy) return;
  const double damp = damping_power * half_dt;
  const double tang = tangential_power * half_dt;
  p.dissipated_damping[i] += damp;
  p.dissipated_damping[j] += damp;
  p.work_tangential[i] += tang;
  p.work_tangential[j] += tang;
}

// Adds one grain–wall contact's outcome to grain i and its reaction to the wall's sums, in the
// order both wall kernels keep (same bits): the count and deepest overlap, the force f, the torque
// −R t with t = n × F_t, the works over the step (their powers times dt: the wall does not move
// with the grain, the whole work is the grain's), and −f with its moment about the wall's
// reference point. The works only if the scene keeps energy accounts.
inline void add_wall_contact_to_grain(ParticleStore& p, DeepestOverlap& deepest, std::uint32_t i, const Wall& w,
                                      ExactSum3& wall_force, ExactSum3& wall_torque, double overlap, const Vec3& n,
                                      const Vec3& f, const Vec3& t, double damping_power, double tangential_power,
                                      double dt, bool energy) {
  ++p.contact_count_next[i];
  deepest.offer(p, i, overlap);
  p.force[i] += f;
  p.torque[i] -= p.radius[i] * t;
  if (energy) {
    p.dissipated_damping[i] += damping_power * dt;
    p.work_tangential[i] += tangential_power * dt;
  }
  const Vec3 contact_point = p.position[i] - p.radius[i] * n;
  wall_force.add(-f);
  wall_torque.add(cross(contact_point - w.reference_point(), -f));
}

// Cohesion laws whose bridges hold water (the capillary bridge).
template <class C>
concept HoldsWater = requires(double* s) {
  C::bridge_water(static_cast<const double*>(s));
  C::set_bridge_water(s, 0.0);
};

// Tangential laws that read the contact's tangential mobility 1/m_t (the regularized Coulomb law's
// implicit viscous branch); for the others the kernel does not compute it.
template <class T>
concept NeedsTangentialMass = T::needs_tangential_mass;

// The per-step fields a law reads of a contact's other body beyond its kinematics (none unless
// the law names them).
template <class Law>
constexpr FieldSet partner_fields_of() {
  if constexpr (requires { Law::partner_fields; }) {
    return Law::partner_fields;
  } else {
    return {};
  }
}

// What every contact's geometry reads of both bodies (grain_geometry).
inline constexpr FieldSet kKinematicFields{StepField::position, StepField::velocity, StepField::angular_velocity};
// What the helpers below read of both bodies: tangential_mobility, water_offer.
inline constexpr FieldSet kMobilityFields{StepField::contact_count};
inline constexpr FieldSet kWaterOfferFields{StepField::water, StepField::contact_count};

template <class N, class T, class C>
struct Interaction {
  // The every-step fields this combination reads of a grain's partner: on several ranks, what
  // every step's ghost update carries (Simulation; ghost_fields in sim/forces.hpp).
  static constexpr FieldSet partner_fields =
      kKinematicFields | partner_fields_of<N>() | partner_fields_of<T>() | partner_fields_of<C>();
  static constexpr bool holds_water = HoldsWater<C>;
  static constexpr bool cohesive = !std::is_same_v<C, NoCohesion>;
  static constexpr int tangential_state_size = T::state_size;
  static constexpr bool needs_tangential_mass = NeedsTangentialMass<T>;
  // A law that asks for a quantity made of its partner's fields names those fields.
  static_assert(!needs_tangential_mass || partner_fields_of<T>().contains(kMobilityFields),
                "a tangential law reading 1/m_t names the fields tangential_mobility reads in its partner_fields");
  static_assert(!holds_water || partner_fields_of<C>().contains(kWaterOfferFields),
                "a cohesion law holding water names the fields water_offer reads in its partner_fields");
  const Bound<N>& normal;
  const Bound<T>& tangential;
  const Bound<C>& cohesion;
  double dt;

  // A contact that does not touch forgets its tangential history. The list's near misses, already
  // clear, are only read: their cache lines stay clean (nothing to write back at large N).
  static void forget_tangential(double* state) {
    for (int k = 0; k < T::state_size; ++k) {
      if (state[k] != 0.0) {
        for (int m = 0; m < T::state_size; ++m) state[m] = 0.0;
        return;
      }
    }
  }

  // Friction and normal force once the geometry is known; the state is [tangential | cohesion].
  void resolve(PairOutcome& out, int mi, int mj, double* state) const {
    const ContactGeometry& g = out.g;
    out.cohesion = C::force(cohesion.table(mi, mj), g, state + T::state_size);
    if (!g.touching()) {
      forget_tangential(state);
      out.acting = out.cohesion != 0.0;
      return;
    }
    out.acting = true;
    const ContactForces f = touching_forces(g, mi, mj, out.cohesion, state);
    out.normal = f.normal;
    out.kt = f.kt;
    out.tangential = f.tangential;
  }

  // A touching contact's forces; the attraction `cohesion` (N) raises the friction bound.
  ContactForces touching_forces(const ContactGeometry& g, int mi, int mj, double cohesion_force, double* state) const {
    return touching_forces(g, normal.table(mi, mj), tangential.table(mi, mj), cohesion_force, state);
  }
  // The same with the pair's parameters looked up (a kernel looking them up once for many contacts).
  ContactForces touching_forces(const ContactGeometry& g, const typename N::Pair& np, const typename T::Pair& tp,
                                double cohesion_force, double* state) const {
    ContactForces f;
    f.normal = N::force(np, g);
    // Friction resists up to μ (F_n − F_coh) with F_coh < 0 the attraction (seed eq. 7).
    const double bound = (f.normal.total() > 0.0 ? f.normal.total() : 0.0) + cohesion_force;
    if constexpr (T::state_size > 0) f.kt = N::tangential_stiffness(np, g);
    f.tangential = T::force(tp, g, bound, f.kt, dt, state);
    return f;
  }

  // Whether the pair can act at all: a dry pair only in contact (the force loop skips the rest
  // without building an outcome; their history is cleared as pair() would), a cohesive one
  // always (its law decides).
  bool may_act(const ParticleStore& p, std::uint32_t i, std::uint32_t j, double* state) const {
    if constexpr (cohesive) {
      return true;
    } else {
      const double rsum = p.radius[i] + p.radius[j];
      if (norm2(p.position[i] - p.position[j]) < rsum * rsum) return true;
      forget_tangential(state);
      return false;
    }
  }

  PairOutcome pair(const ParticleStore& p, std::uint32_t i, std::uint32_t j, double* state) const {
    PairOutcome out;
    const Vec3 d = p.position[i] - p.position[j];
    const double dist2 = norm2(d);
    const double ri = p.radius[i], rj = p.radius[j];
    const double rsum = ri + rj;
    if constexpr (std::is_same_v<C, NoCohesion>) {  // dry: nothing acts beyond contact
      if (dist2 >= rsum * rsum) {
        forget_tangential(state);
        return out;
      }
    }
    ContactGeometry& g = out.g;
    grain_geometry(g, d, dist2, p.velocity[i] - p.velocity[j], ri * p.angular_velocity[i] + rj * p.angular_velocity[j],
                   ri, rj, p.inv_mass[i], p.inv_mass[j]);
    if constexpr (NeedsTangentialMass<T>) g.inv_tangential_mass = tangential_mobility(p, i) + tangential_mobility(p, j);
    if constexpr (holds_water) g.water_offered = water_offer(p, i) + water_offer(p, j);
    resolve(out, p.material[i], p.material[j], state);
    return out;
  }

  // A grain offers a new bridge an equal share of its free water per contact it has.
  static double water_offer(const ParticleStore& p, std::uint32_t i) { return p.water[i] / contact_share(p, i); }

  double bridge_water(const double* state) const {
    if constexpr (holds_water) return C::bridge_water(state + T::state_size);
    return 0.0;
  }
  void set_bridge_water(double* state, double v) const {
    if constexpr (holds_water) C::set_bridge_water(state + T::state_size, v);
  }

  // After pair(): books the water moved between the grains and their bridge when it formed or
  // broke (water from the grains only). A new bridge takes from each grain in proportion to its
  // offer; a broken one gives half to each. The takes and returns go to water_change (applied by
  // apply_water_change after the loop), so total water is conserved to round-off.
  void exchange_water(ParticleStore& p, std::uint32_t i, std::uint32_t j, double before, double after) const {
    if constexpr (holds_water) {
      if (before == after || !cohesion.table(p.material[i], p.material[j]).from_grains) return;
      if (before == 0.0) {
        const double oi = water_offer(p, i), oj = water_offer(p, j);
        const double taken = after / (oi + oj);
        p.water_change[i] -= taken * oi;
        p.water_change[j] -= taken * oj;
      } else if (after == 0.0) {
        p.water_change[i] += 0.5 * before;
        p.water_change[j] += 0.5 * before;
      }
    }
  }

  // Grain i against a wall (infinite mass and radius, never cohesive).
  PairOutcome wall(const ParticleStore& p, std::uint32_t i, const Wall& w, double* state) const {
    PairOutcome out;
    const double ri = p.radius[i];
    const WallContact c = wall_contact(w.shape, w.displacement, p.position[i], ri);
    if (!c.active || c.gap >= 0.0) {
      forget_tangential(state);
      return out;
    }
    ContactGeometry& g = out.g;
    wall_geometry(g, c.normal, c.gap, p.velocity[i] - w.velocity, ri * p.angular_velocity[i], ri, p.inv_mass[i]);
    if constexpr (NeedsTangentialMass<T>) g.inv_tangential_mass = tangential_mobility(p, i);
    out.acting = true;
    const ContactForces f = touching_forces(g, p.material[i], w.material, 0.0, state);
    out.normal = f.normal;
    out.kt = f.kt;
    out.tangential = f.tangential;
    return out;
  }
};

// Calls f(Interaction<N, T, C>) with the scene's laws: the one dispatch, outside any loop.
template <class F>
decltype(auto) with_interaction(const LawSet& laws, double dt, F&& f) {
  return std::visit(
      [&](const auto& n, const auto& t, const auto& c) {
        using N = typename std::decay_t<decltype(n)>::law;
        using T = typename std::decay_t<decltype(t)>::law;
        using C = typename std::decay_t<decltype(c)>::law;
        return f(Interaction<N, T, C>{n, t, c, dt});
      },
      laws.normal, laws.tangential, laws.cohesion);
}

}  // namespace sable
