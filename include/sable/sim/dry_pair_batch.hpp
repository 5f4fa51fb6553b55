// The grain–grain force kernel of dry scenes, in three passes over batches of a block's touching
// pairs (the gather–compute–scatter of vectorised MD kernels):
//   offer   — each list entry: near misses forget their history, touching pairs join the batch with
//             the data their laws read (scalar: the loads are scattered anyway);
//   compute — the laws on every lane of the batch (contact_lanes.hpp: SIMD code, the same bits as
//             the one-pair-at-a-time path);
//   apply   — the lanes' forces, torques and energies added to the grains in list order.
// A grain's contributions are added in the order of the list entries, as in the one-pair-at-a-time
// loop: the same bits for any batch boundary, thread and rank count. Each thread has its batch and
// flushes it when it has run its blocks of a color (blocks of one color share no grain they write).
#pragma once

#include <cstdint>

#include "sable/neighbor/verlet_list.hpp"
#include "sable/sim/contact_lanes.hpp"

namespace sable {

template <class Law>
class DryPairBatch {
 public:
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
    const int l = lanes_.n;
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
    if constexpr (Law::needs_tangential_mass) itm_[l] = tangential_mobility(p_, i) + tangential_mobility(p_, j);
    lanes_.mi[l] = p_.material[i], lanes_.mj[l] = p_.material[j];
    lanes_.load_state(l, list_.state(k));
    if (++lanes_.n == Lanes::capacity) flush();
  }

  void flush() {
    if (lanes_.n == 0) return;
    lanes_.evaluate(law_, [this](int l, ContactGeometry& g) {
      grain_geometry(g, {dx_[l], dy_[l], dz_[l]}, dist2_[l], {vx_[l], vy_[l], vz_[l]}, {wx_[l], wy_[l], wz_[l]},
                     ri_[l], rj_[l], imi_[l], imj_[l]);
      if constexpr (Law::needs_tangential_mass) g.inv_tangential_mass = itm_[l];
    });
    apply();
    lanes_.n = 0;
  }

 private:
  using Lanes = ContactLanes<Law>;
  template <class T>
  using Array = typename Lanes::template Lanes<T>;

  void apply() {
    const Lanes& r = lanes_;
    const double half_dt = 0.5 * law_.dt;  // energy bookkeeping, half to each grain
    for (int l = 0; l < r.n; ++l) {
      add_pair_to_grains(p_, gi_[l], gj_[l], true, r.overlap[l], {r.fx[l], r.fy[l], r.fz[l]}, {r.tx[l], r.ty[l], r.tz[l]},
                         r.damping_power[l], r.tangential_power[l], half_dt);
      r.store_state(l, list_.state(entry_[l]));
    }
  }

  const Law& law_;
  ParticleStore& p_;
  PairList& list_;
  Lanes lanes_;
  Array<std::uint32_t> gi_, gj_, entry_;
  alignas(64) Array<double> dx_, dy_, dz_, dist2_, vx_, vy_, vz_, wx_, wy_, wz_, ri_, rj_, imi_, imj_, itm_;
};

}  // namespace sable
