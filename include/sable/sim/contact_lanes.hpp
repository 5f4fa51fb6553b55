// Lanes of touching contacts for a batched kernel (dry_pair_batch.hpp, wall_batch.hpp): the
// contacts' geometry inputs (the kernel's Inputs: lane arrays and geometry(l, g)), materials and
// history per lane, the loop that runs the laws over the lanes, and what it gives back per lane.
// The loop stores nothing but lane arrays, so the compiler turns it into SIMD code; when every lane
// has the same material pair the laws' parameters are read once (per-lane table lookups would be
// gathers, and a `bool` parameter cannot be gathered: no vectorisation). Each lane calls the same
// inline law functions as the one-contact-at-a-time path: same bits.
//
// What makes GCC 12 vectorise the loop in every instance, not only where its heuristics happen to
// allow: the inputs, history and results are members of one object (the alias analysis sees
// disjoint offsets from one base instead of asking for run-time overlap checks, which it gives up
// on beyond 10), the parameters are local copies (not reloaded after each store), and the loop's
// calls are inlined whatever the translation unit's inline budget (gnu::flatten).
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "sable/sim/pair_interaction.hpp"

namespace sable {

inline constexpr int kContactLanes = 32;

template <class Law, class Inputs>
struct ContactLanes {
  static constexpr int capacity = kContactLanes;
  // History doubles of a contact (the tangential law's; the batched contacts carry no cohesion).
  static constexpr int width = Law::tangential_state_size;
  static constexpr std::size_t slots = width > 0 ? width : 1;
  template <class T>
  using Lanes = std::array<T, capacity>;

  int n = 0;  // lanes in use
  Inputs in;  // per lane: what in.geometry(l, g) turns into the contact geometry
  Lanes<int> mi, mj;  // materials of the two bodies
  alignas(64) std::array<Lanes<double>, slots> state;  // history, one lane array per double
  // Results: force on body i (N), n × F_t (N, the torque on i per unit branch length is −R_i times
  // it), the normal dashpot's and the tangential force's power (W), the overlap (m).
  alignas(64) Lanes<double> fx, fy, fz, tx, ty, tz, damping_power, tangential_power, overlap;

  void load_state(int l, const double* s) {
    for (int m = 0; m < width; ++m) state[static_cast<std::size_t>(m)][l] = s[m];
  }
  void store_state(int l, double* s) const {
    for (int m = 0; m < width; ++m) s[m] = state[static_cast<std::size_t>(m)][l];
  }

  // The laws on every lane, then apply() takes the results; the lanes are then free again.
  template <class Apply>
  void flush(const Law& law, Apply&& apply) {
    if (n == 0) return;
    evaluate(law);
    apply();
    n = 0;
  }

  // The laws on every lane.
  void evaluate(const Law& law) {
    bool one_pair = true;
    for (int l = 1; l < n; ++l) one_pair = one_pair && mi[l] == mi[0] && mj[l] == mj[0];
    if (one_pair) {
      run_one_pair(law, law.normal.table(mi[0], mj[0]), law.tangential.table(mi[0], mj[0]));
    } else {
      run_mixed(law);
    }
  }

 private:
  using NormalPair = typename std::decay_t<decltype(std::declval<const Law&>().normal.table(0, 0))>;
  using TangentialPair = typename std::decay_t<decltype(std::declval<const Law&>().tangential.table(0, 0))>;

  // np, tp by value: locals that no lane store can change.
  [[gnu::flatten]] void run_one_pair(const Law& law_ref, const NormalPair np, const TangentialPair tp) {
    const Law law = law_ref;  // a local copy: the stores below cannot alias its references
    for (int l = 0; l < n; ++l) lane(law, l, np, tp);
  }
  // Several material pairs: a table lookup per lane (scalar code).
  void run_mixed(const Law& law) {
    for (int l = 0; l < n; ++l) lane(law, l, law.normal.table(mi[l], mj[l]), law.tangential.table(mi[l], mj[l]));
  }

  void lane(const Law& law, int l, const NormalPair& np, const TangentialPair& tp) {
    ContactGeometry g;
    in.geometry(l, g);
    std::array<double, slots> s;  // the contact's history, as the law reads it
    for (int m = 0; m < width; ++m) s[static_cast<std::size_t>(m)] = state[static_cast<std::size_t>(m)][l];
    const ContactForces f = law.touching_forces(g, np, tp, 0.0, s.data());
    for (int m = 0; m < width; ++m) state[static_cast<std::size_t>(m)][l] = s[static_cast<std::size_t>(m)];
    const Vec3 force = f.normal.total() * g.normal + f.tangential;
    fx[l] = force.x, fy[l] = force.y, fz[l] = force.z;
    const Vec3 t = cross(g.normal, f.tangential);
    tx[l] = t.x, ty[l] = t.y, tz[l] = t.z;
    damping_power[l] = f.normal.damping * g.overlap_rate;
    tangential_power[l] = dot(f.tangential, g.tangential_velocity);
    overlap[l] = g.overlap();
  }
};

}  // namespace sable
