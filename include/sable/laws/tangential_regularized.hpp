// Seed eq. 7, regularized Coulomb friction without history:
//   F_t = −min(K_t |v_t|, μ (F_n − F_coh)) v_t/|v_t|.
// With the study's K_t = 0.6e6 N s/m, dt = 1e-6 s and a 3 mm glass bead, K_t dt/m_t ≈ 6e4: the
// explicit viscous branch is unstable (it would need K_t dt/m_t < 2) and flips v_t every step.
// We integrate the viscous branch implicitly (backward Euler on the sliding velocity):
//   v_t⁺ = v_t − dt F/m_t,  F = −K_t v_t⁺   ⇒   F = −K_t v_t / (1 + K_t dt / m_t),
// with 1/m_t = z1 (1/m1 + R1²/I1) + z2 (1/m2 + R2²/I2) the contact's tangential mobility, each
// body's weighted by its number of contacts z (≥ 1): a grain's contacts then share the correction
// instead of each removing the whole slip (which, with two contacts, would reverse it every step).
// The result is stable, tends to the explicit law as K_t dt/m_t → 0, and for a stiff K_t brings the
// sliding velocity to rest within about one step without reversing it. The Coulomb cap
// μ(F_n − F_coh) is applied after, unchanged. See docs/physics.md, "Regularized Coulomb".
#pragma once

#include <array>
#include <cmath>

#include "sable/core/step_fields.hpp"
#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"
#include "sable/laws/shared_parameters.hpp"

namespace sable {

struct RegularizedCoulomb {
  static constexpr const char* name = "regularized";
  static constexpr std::array parameters{
      kFrictionParameter, LawParameter{"tangential_viscosity", "K_t of eq. 7", "N s/m", "0.6e6", "[0, ∞)", "seed Table 1",
                                       &PairProperties::tangential_viscosity, Range::non_negative()}};
  static constexpr int state_size = 0;
  static constexpr bool needs_tangential_mass = true;  // the implicit viscous branch reads 1/m_t
  // 1/m_t weights each body's mobility by its contact count, the partner's included.
  static constexpr FieldSet partner_fields{StepField::contact_count};
  struct Pair {
    double mu = 0.0;        // -
    double viscosity = 0.0; // K_t, N s/m
    static Pair from(const PairProperties& p) { return {p.friction, p.tangential_viscosity}; }
  };

  // bound = F_n − F_coh (≥ 0), the load that friction can resist.
  static Vec3 force(const Pair& p, const ContactGeometry& g, double bound, double /*kt*/, double dt, double*) {
    const double speed = norm(g.tangential_velocity);
    if (speed == 0.0) return {};
    const double viscous = p.viscosity / (1.0 + p.viscosity * dt * g.inv_tangential_mass) * speed;
    const double coulomb = p.mu * bound;
    const double magnitude = viscous < coulomb ? viscous : coulomb;
    return (-magnitude / speed) * g.tangential_velocity;
  }
  static double elastic_energy(const Pair&, double, const double*) { return 0.0; }
  static void flip(double*) {}
};

}  // namespace sable
