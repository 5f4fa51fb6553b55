// The grain–wall force kernel in batches, as dry_pair_batch.hpp does for grain pairs:
//   offer   — each wall list entry: the wall's gap and normal (scalar: a wall shape is a variant),
//             near misses forget their history, touching contacts join the batch;
//   compute — the laws on every lane (contact_lanes.hpp: SIMD code, the same bits as one at a time);
//   apply   — forces, torques, works and counts added to the grains in list order, the reactions to
//             the walls' exact sums (order-independent).
// Walls are never cohesive, so wet scenes batch their wall contacts too. A batch holds contacts of
// one material pair (it is flushed when the pair changes): the laws' parameters are then read once
// and the loop vectorises; the flush points do not change any bit.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sable/core/exact_sum.hpp"
#include "sable/neighbor/verlet_list.hpp"
#include "sable/sim/contact_lanes.hpp"
#include "sable/walls/wall.hpp"

namespace sable {

// A grain–wall contact's geometry inputs per lane: the wall's normal and gap, v_i − v_wall, R_i ω_i,
// R_i, 1/m_i and (if the law reads it) the tangential mobility.
template <class Law>
struct GrainWallInputs {
  template <class T>
  using Array = std::array<T, kContactLanes>;
  alignas(64) Array<double> nx, ny, nz, gap, vx, vy, vz, sx, sy, sz, r, im, itm;
  void geometry(int l, ContactGeometry& g) const {
    wall_geometry(g, {nx[l], ny[l], nz[l]}, gap[l], {vx[l], vy[l], vz[l]}, {sx[l], sy[l], sz[l]}, r[l], im[l]);
    if constexpr (Law::needs_tangential_mass) g.inv_tangential_mass = itm[l];
  }
};

template <class Law>
class WallBatch {
 public:
  // force, torque: this thread's sums of the grains' push on each wall (one per wall); deepest:
  // this thread's deepest overlap; energy: whether the scene keeps energy accounts.
  WallBatch(const Law& law, ParticleStore& p, PairList& list, const std::vector<Wall>& walls,
            std::span<ExactSum3> force, std::span<ExactSum3> torque, DeepestOverlap& deepest, bool energy)
      : law_(law), p_(p), list_(list), walls_(walls), force_(force), torque_(torque), deepest_(deepest), energy_(energy) {}
  WallBatch(const WallBatch&) = delete;
  WallBatch& operator=(const WallBatch&) = delete;
  // The caller flushes before anyone reads the grains or the sums.

  // Grain i's wall list entries, in list order.
  void offer_grain(std::uint32_t i) {
    for (std::uint32_t k = list_.row_start[i]; k < list_.row_start[i + 1]; ++k) offer(i, k);
  }

  void flush() { lanes_.flush(law_, [this] { apply(); }); }

 private:
  using Lanes = ContactLanes<Law, GrainWallInputs<Law>>;

  // Wall list entry k of grain i.
  void offer(std::uint32_t i, std::uint32_t k) {
    const std::uint32_t wi = list_.partner[k];
    const Wall& w = walls_[wi];
    const double r = p_.radius[i];
    const WallContact c = wall_contact(w.shape, w.displacement, p_.position[i], r);
    if (!c.active || c.gap >= 0.0) {
      Law::forget_tangential(list_.state(k));
      return;
    }
    const int mi = p_.material[i];
    if (lanes_.n > 0 && (mi != lanes_.mi[0] || w.material != lanes_.mj[0])) flush();
    const int l = lanes_.n;
    grain_[l] = i;
    wall_[l] = wi;
    entry_[l] = k;
    auto& in = lanes_.in;
    in.nx[l] = c.normal.x, in.ny[l] = c.normal.y, in.nz[l] = c.normal.z;
    in.gap[l] = c.gap;
    const Vec3 v = p_.velocity[i] - w.velocity;
    in.vx[l] = v.x, in.vy[l] = v.y, in.vz[l] = v.z;
    const Vec3 s = r * p_.angular_velocity[i];
    in.sx[l] = s.x, in.sy[l] = s.y, in.sz[l] = s.z;
    in.r[l] = r;
    in.im[l] = p_.inv_mass[i];
    if constexpr (Law::needs_tangential_mass) in.itm[l] = tangential_mobility(p_, i);
    lanes_.mi[l] = mi, lanes_.mj[l] = w.material;
    lanes_.load_state(l, list_.state(k));
    if (++lanes_.n == Lanes::capacity) flush();
  }

  void apply() {
    const Lanes& r = lanes_;
    const double dt = law_.dt;
    for (int l = 0; l < r.n; ++l) {
      const std::uint32_t wi = wall_[l];
      add_wall_contact_to_grain(p_, deepest_, grain_[l], walls_[wi], force_[wi], torque_[wi], r.overlap[l],
                                {r.in.nx[l], r.in.ny[l], r.in.nz[l]}, {r.fx[l], r.fy[l], r.fz[l]},
                                {r.tx[l], r.ty[l], r.tz[l]}, r.damping_power[l], r.tangential_power[l], dt, energy_);
      r.store_state(l, list_.state(entry_[l]));
    }
  }

  const Law& law_;
  ParticleStore& p_;
  PairList& list_;
  const std::vector<Wall>& walls_;
  std::span<ExactSum3> force_, torque_;
  DeepestOverlap& deepest_;
  bool energy_;
  Lanes lanes_;
  std::array<std::uint32_t, kContactLanes> grain_, wall_, entry_;
};

}  // namespace sable
