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

#include <array>
#include <cstdint>

#include "sable/neighbor/verlet_list.hpp"
#include "sable/sim/contact_lanes.hpp"

namespace sable {

// A grain pair's geometry inputs per lane: d = x_i − x_j and |d|², v_i − v_j, R_i ω_i + R_j ω_j,
// the radii, 1/m and (if the law reads it) the tangential mobility.
template <class Law>
struct GrainPairInputs {
  template <class T>
  using Array = std::array<T, kContactLanes>;
  alignas(64) Array<double> dx, dy, dz, dist2, vx, vy, vz, wx, wy, wz, ri, rj, imi, imj, itm;
  void geometry(int l, ContactGeometry& g) const {
    grain_geometry(g, {dx[l], dy[l], dz[l]}, dist2[l], {vx[l], vy[l], vz[l]}, {wx[l], wy[l], wz[l]}, ri[l], rj[l],
                   imi[l], imj[l]);
    if constexpr (Law::needs_tangential_mass) g.inv_tangential_mass = itm[l];
  }
};

template <class Law>
class DryPairBatch {
 public:
  // deepest: this thread's deepest overlap; energy: whether the scene keeps energy accounts.
  DryPairBatch(const Law& law, ParticleStore& p, PairList& list, DeepestOverlap& deepest, bool energy)
      : law_(law), p_(p), list_(list), deepest_(deepest), energy_(energy) {}
  DryPairBatch(const DryPairBatch&) = delete;
  DryPairBatch& operator=(const DryPairBatch&) = delete;
  // The caller flushes before anyone reads the grains (the traversal's color_done).

  // List entry k = (i, j). Inlined into the traversal's block loop whatever the caller's inline
  // budget (a worker that also runs wall contacts made GCC call it: the pair phase ~15 % slower).
  [[gnu::always_inline]] void offer(std::uint32_t i, std::uint32_t j, std::uint32_t k) {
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
    auto& in = lanes_.in;
    in.dx[l] = d.x, in.dy[l] = d.y, in.dz[l] = d.z;
    in.dist2[l] = dist2;
    const Vec3 v = p_.velocity[i] - p_.velocity[j];
    in.vx[l] = v.x, in.vy[l] = v.y, in.vz[l] = v.z;
    const Vec3 w = ri * p_.angular_velocity[i] + rj * p_.angular_velocity[j];
    in.wx[l] = w.x, in.wy[l] = w.y, in.wz[l] = w.z;
    in.ri[l] = ri, in.rj[l] = rj;
    in.imi[l] = p_.inv_mass[i], in.imj[l] = p_.inv_mass[j];
    if constexpr (Law::needs_tangential_mass) in.itm[l] = tangential_mobility(p_, i) + tangential_mobility(p_, j);
    lanes_.mi[l] = p_.material[i], lanes_.mj[l] = p_.material[j];
    lanes_.load_state(l, list_.state(k));
    if (++lanes_.n == Lanes::capacity) flush();
  }

  void flush() { lanes_.flush(law_, [this] { apply(); }); }

 private:
  using Lanes = ContactLanes<Law, GrainPairInputs<Law>>;

  [[gnu::always_inline]] void apply() {
    const Lanes& r = lanes_;
    const double half_dt = 0.5 * law_.dt;  // energy bookkeeping, half to each grain
    DeepestOverlap deepest = deepest_;      // a local: the grains' stores cannot change it
    for (int l = 0; l < r.n; ++l) {
      add_pair_to_grains(p_, deepest, gi_[l], gj_[l], true, r.overlap[l], {r.fx[l], r.fy[l], r.fz[l]}, {r.tx[l], r.ty[l], r.tz[l]},
                         r.damping_power[l], r.tangential_power[l], half_dt, energy_);
      r.store_state(l, list_.state(entry_[l]));
    }
    deepest_ = deepest;
  }

  const Law& law_;
  ParticleStore& p_;
  PairList& list_;
  DeepestOverlap& deepest_;
  bool energy_;
  Lanes lanes_;
  std::array<std::uint32_t, kContactLanes> gi_, gj_, entry_;
};

}  // namespace sable
