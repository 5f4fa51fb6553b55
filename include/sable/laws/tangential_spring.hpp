// Cundall & Strack (1979) tangential spring with history, capped by Coulomb: the elastic tangential
// displacement ξ grows with the sliding velocity, ξ ← ξ + v_t dt, is turned into the current tangent
// plane every step (its length kept), gives F_t = −k_t ξ − c_t v_t, and is cut back when
// |F_t| > μ (F_n − F_coh) so that k_t ξ = −(F_t + c_t v_t) on the cone (as LAMMPS gran/*/history).
// k_t comes from the normal law: Mindlin's 8 G* √(R* δ) with Hertz, k_t/k_n × K_n with the linear
// spring. c_t = 2 ζ √(k_t m*) with ζ the normal damping ratio (tangential damping as in LIGGGHTS).
// State: ξ (m), as seen from body i.
#pragma once

#include <array>
#include <cmath>

#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"
#include "sable/laws/restitution.hpp"
#include "sable/laws/shared_parameters.hpp"

namespace sable {

struct TangentialSpring {
  static constexpr const char* name = "spring";
  static constexpr std::array parameters{kFrictionParameter, kRestitutionParameter};
  static constexpr int state_size = 3;
  struct Pair {
    double mu = 0.0;
    double zeta = 0.0;
    static Pair from(const PairProperties& p) { return {p.friction, damping_ratio_from_restitution(p.restitution)}; }
  };

  static Vec3 force(const Pair& p, const ContactGeometry& g, double bound, double kt, double dt, double* state) {
    Vec3 xi{state[0], state[1], state[2]};
    // Turn ξ into the current tangent plane, keeping its length.
    const double len2 = norm2(xi);
    if (len2 > 0.0) {
      xi -= dot(xi, g.normal) * g.normal;
      const double l2 = norm2(xi);
      if (l2 > 0.0) xi *= std::sqrt(len2 / l2);
    }
    xi += dt * g.tangential_velocity;
    const double ct = 2.0 * p.zeta * std::sqrt(kt * g.m_eff);
    Vec3 ft = -kt * xi - ct * g.tangential_velocity;
    const double cap = p.mu * bound;
    const double f2 = norm2(ft);
    if (f2 > cap * cap) {
      ft *= cap / std::sqrt(f2);
      xi = kt > 0.0 ? (-1.0 / kt) * (ft + ct * g.tangential_velocity) : Vec3{};
    }
    state[0] = xi.x;
    state[1] = xi.y;
    state[2] = xi.z;
    return ft;
  }
  static double elastic_energy(const Pair&, double kt, const double* state) {
    return 0.5 * kt * (state[0] * state[0] + state[1] * state[1] + state[2] * state[2]);
  }
  static void flip(double* state) {
    state[0] = -state[0];
    state[1] = -state[1];
    state[2] = -state[2];
  }
};

}  // namespace sable
