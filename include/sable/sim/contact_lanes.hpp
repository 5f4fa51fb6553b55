// Lanes of touching contacts for a batched kernel (dry_pair_batch.hpp): the
// laws' materials and history per lane, the loop that runs the laws over the lanes, and what it
// gives back per lane. The loop stores nothing but lane arrays, so the compiler turns it into SIMD
// code; when every lane has the same material pair the laws' parameters are read once (per-lane
// table lookups would be gathers, and a `bool` parameter cannot be gathered: no vectorisation).
// Each lane calls the same inline law functions as the one-contact-at-a-time path: same bits.
#pragma once

#include <array>
#include <cstddef>

#include "sable/sim/pair_interaction.hpp"

namespace sable {

template <class Law>
struct ContactLanes {
  static constexpr int capacity = 32;
  // History doubles of a contact (the tangential law's; the batched contacts carry no cohesion).
  static constexpr int width = Law::tangential_state_size;
  static constexpr std::size_t slots = width > 0 ? width : 1;
  template <class T>
  using Lanes = std::array<T, capacity>;

  int n = 0;  // lanes in use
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

  // The laws on every lane; geometry(l, g) fills lane l's contact geometry.
  template <class Geometry>
  void evaluate(const Law& law, Geometry&& geometry) {
    bool one_pair = true;
    for (int l = 1; l < n; ++l) one_pair = one_pair && mi[l] == mi[0] && mj[l] == mj[0];
    if (one_pair) {
      const auto& np = law.normal.table(mi[0], mj[0]);
      const auto& tp = law.tangential.table(mi[0], mj[0]);
      run(law, geometry, [&](int) -> const auto& { return np; }, [&](int) -> const auto& { return tp; });
    } else {
      run(law, geometry, [&](int l) -> const auto& { return law.normal.table(mi[l], mj[l]); },
          [&](int l) -> const auto& { return law.tangential.table(mi[l], mj[l]); });
    }
  }

 private:
  template <class Geometry, class NormalPair, class TangentialPair>
  void run(const Law& law_ref, Geometry& geometry, NormalPair&& normal_pair, TangentialPair&& tangential_pair) {
    const Law law = law_ref;  // a local copy: the stores below cannot alias its references
    for (int l = 0; l < n; ++l) {
      ContactGeometry g;
      geometry(l, g);
      std::array<double, slots> s;  // the contact's history, as the law reads it
      for (int m = 0; m < width; ++m) s[static_cast<std::size_t>(m)] = state[static_cast<std::size_t>(m)][l];
      const ContactForces f = law.touching_forces(g, normal_pair(l), tangential_pair(l), 0.0, s.data());
      for (int m = 0; m < width; ++m) state[static_cast<std::size_t>(m)][l] = s[static_cast<std::size_t>(m)];
      const Vec3 force = f.normal.total() * g.normal + f.tangential;
      fx[l] = force.x, fy[l] = force.y, fz[l] = force.z;
      const Vec3 t = cross(g.normal, f.tangential);
      tx[l] = t.x, ty[l] = t.y, tz[l] = t.z;
      damping_power[l] = f.normal.damping * g.overlap_rate;
      tangential_power[l] = dot(f.tangential, g.tangential_velocity);
      overlap[l] = g.overlap();
    }
  }
};

}  // namespace sable
