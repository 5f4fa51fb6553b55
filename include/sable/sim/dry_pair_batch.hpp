// The grain–grain force kernel of dry scenes, in three passes over batches of a block's touching
// pairs (the gather–compute–scatter of vectorised MD kernels):
//   offer   — each list entry: near misses forget their history, touching pairs join the batch with
//             the data their laws read (scalar: the loads are scattered anyway);
//   compute — the laws on every lane of the batch, a loop with no stores to the grains, which the
//             compiler turns into SIMD code (the laws are the same inline functions the scalar
//             path calls, so a contact gets the same bits in either);
//   apply   — the lanes' forces, torques and energies added to the grains in list order.
// A grain's contributions are added in the order of the list entries, as in the one-pair-at-a-time
// loop: the same bits for any batch boundary, thread and rank count. The batch lives on the stack
// of the thread running the block and is flushed at the block's end.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "sable/neighbor/verlet_list.hpp"
#include "sable/sim/pair_interaction.hpp"

namespace sable {

template <class Law>
class DryPairBatch {
 public:
  static constexpr int capacity = 32;
  // History doubles of a contact (the tangential law's; dry scenes carry no cohesion state).
  static constexpr int width = Law::tangential_state_size;
  static constexpr std::size_t slots = width > 0 ? width : 1;

  DryPairBatch(const Law& law, ParticleStore& p, PairList& list) : law_(law), p_(p), list_(list) {}
  DryPairBatch(const DryPairBatch&) = delete;
  DryPairBatch& operator=(const DryPairBatch&) = delete;
  // The caller flushes before anyone reads the grains (the traversal's color_done).

  // List entry k = (i, j).
  void offer(std::uint32_t i, std::uint32_t j, std::uint32_t k) {
    const Vec3 d = p_.position[i] - p_.position[j];
    const double dist2 = norm2(d);
    const double ri = p_.radius[i], rj = p_.radius[j];
    const double rsum = ri + rj;
    if (!(dist2 < rsum * rsum)) {
      Law::forget_tangential(list_.state(k));
      return;
    }
    const int l = n_;
    gi_[l] = i;
    gj_[l] = j;
    entry_[l] = k;
    dx_[l] = d.x, dy_[l] = d.y, dz_[l] = d.z;
    dist2_[l] = dist2;
    const Vec3 v = p_.velocity[i] - p_.velocity[j];
    vx_[l] = v.x, vy_[l] = v.y, vz_[l] = v.z;
    const Vec3 w = ri * p_.angular_velocity[i] + rj * p_.angular_velocity[j];
    wx_[l] = w.x, wy_[l] = w.y, wz_[l] = w.z;
    ri_[l] = ri, rj_[l] = rj;
    imi_[l] = p_.inv_mass[i], imj_[l] = p_.inv_mass[j];
    if constexpr (Law::needs_tangential_mass)
      itm_[l] = tangential_mobility(p_, i) + tangential_mobility(p_, j);
    mi_[l] = p_.material[i], mj_[l] = p_.material[j];
    const double* s = list_.state(k);
    for (int m = 0; m < width; ++m) state_[m][l] = s[m];
    if (++n_ == capacity) flush();
  }

  void flush() {
    if (n_ == 0) return;
    compute();
    apply();
    n_ = 0;
  }

 private:
  void compute() {
    // A batch of one material pair (every batch of a one-material packing) reads the laws'
    // parameters once: the loop then has no gathers from the tables and vectorises.
    bool one_pair = true;
    for (int l = 1; l < n_; ++l) one_pair = one_pair && mi_[l] == mi_[0] && mj_[l] == mj_[0];
    if (one_pair) {
      const auto& np = law_.normal.table(mi_[0], mj_[0]);
      const auto& tp = law_.tangential.table(mi_[0], mj_[0]);
      compute_lanes([&](int) -> const auto& { return np; }, [&](int) -> const auto& { return tp; });
    } else {
      compute_lanes([&](int l) -> const auto& { return law_.normal.table(mi_[l], mj_[l]); },
                    [&](int l) -> const auto& { return law_.tangential.table(mi_[l], mj_[l]); });
    }
  }

  template <class NormalPair, class TangentialPair>
  void compute_lanes(NormalPair&& normal_pair, TangentialPair&& tangential_pair) {
    const int n = n_;
    const Law law = law_;  // a local copy: the stores below cannot alias its references
    for (int l = 0; l < n; ++l) {
      ContactGeometry g;
      grain_geometry(g, {dx_[l], dy_[l], dz_[l]}, dist2_[l], {vx_[l], vy_[l], vz_[l]}, {wx_[l], wy_[l], wz_[l]},
                     ri_[l], rj_[l], imi_[l], imj_[l]);
      if constexpr (Law::needs_tangential_mass) g.inv_tangential_mass = itm_[l];
      std::array<double, slots> state;  // the contact's history, as the law reads it
      for (int m = 0; m < width; ++m) state[m] = state_[m][l];
      const ContactForces f = law.touching_forces(g, normal_pair(l), tangential_pair(l), 0.0, state.data());
      for (int m = 0; m < width; ++m) state_[m][l] = state[m];
      const Vec3 force = f.normal.total() * g.normal + f.tangential;
      fx_[l] = force.x, fy_[l] = force.y, fz_[l] = force.z;
      const Vec3 t = cross(g.normal, f.tangential);  // torque per unit branch length, on i: −R_i n × F_t
      tx_[l] = t.x, ty_[l] = t.y, tz_[l] = t.z;
      damping_power_[l] = f.normal.damping * g.overlap_rate;
      tangential_power_[l] = dot(f.tangential, g.tangential_velocity);
      overlap_[l] = g.overlap();
    }
  }

  void apply() {
    auto& p = p_;
    const double half_dt = 0.5 * law_.dt;  // energy bookkeeping, half to each grain
    for (int l = 0; l < n_; ++l) {
      const std::uint32_t i = gi_[l], j = gj_[l];
      ++p.contact_count_next[i];
      ++p.contact_count_next[j];
      p.deepest_overlap[i] = std::max(p.deepest_overlap[i], overlap_[l]);
      p.deepest_overlap[j] = std::max(p.deepest_overlap[j], overlap_[l]);
      const Vec3 f{fx_[l], fy_[l], fz_[l]};
      p.force[i] += f;
      p.force[j] -= f;
      const Vec3 t{tx_[l], ty_[l], tz_[l]};
      p.torque[i] -= p.radius[i] * t;
      p.torque[j] -= p.radius[j] * t;
      const double damp = damping_power_[l] * half_dt;
      const double tang = tangential_power_[l] * half_dt;
      p.dissipated_damping[i] += damp;
      p.dissipated_damping[j] += damp;
      p.work_tangential[i] += tang;
      p.work_tangential[j] += tang;
      double* s = list_.state(entry_[l]);
      for (int m = 0; m < width; ++m) s[m] = state_[m][l];
    }
  }

  template <class T>
  using Lanes = std::array<T, capacity>;

  const Law& law_;
  ParticleStore& p_;
  PairList& list_;
  int n_ = 0;
  Lanes<std::uint32_t> gi_, gj_, entry_;
  alignas(64) Lanes<double> dx_, dy_, dz_, dist2_, vx_, vy_, vz_, wx_, wy_, wz_, ri_, rj_, imi_, imj_, itm_;
  Lanes<int> mi_, mj_;
  alignas(64) std::array<Lanes<double>, slots> state_;  // history, one lane array per double
  alignas(64) Lanes<double> fx_, fy_, fz_, tx_, ty_, tz_, damping_power_, tangential_power_, overlap_;
};

}  // namespace sable
