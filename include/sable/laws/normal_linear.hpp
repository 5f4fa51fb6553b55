// CTC2: linear spring with a dashpot, F_n = K_n δ + c δ̇ (seed eq. 3).
// c = 2ζ√(K_n m*) with ζ from the restitution coefficient, so that e is met exactly.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"
#include "sable/laws/restitution.hpp"
#include "sable/laws/shared_parameters.hpp"

namespace sable {

struct LinearSpring {
  static constexpr const char* name = "linear";
  static constexpr std::array parameters{
      kRestitutionParameter,
      LawParameter{"normal_stiffness", "K_n of CTC2", "N/m", "1e6", "(0, ∞)", "seed Table 1",
                   &PairProperties::normal_stiffness, Range::positive()},
      LawParameter{"tangential_stiffness_ratio", "k_t / K_n of the tangential spring with CTC2", "–", "2/7", "(0, ∞)",
                   "LAMMPS `gran/hooke/history` default", &PairProperties::tangential_stiffness_ratio,
                   Range::positive()},
      kLimitDampingParameter};

  struct Pair {
    double kn = 0.0;            // N/m
    double zeta = 0.0;          // damping ratio
    double kt_ratio = 0.0;      // tangential/normal stiffness for a tangential spring
    bool limit_damping = false;
    static Pair from(const PairProperties& p) {
      return {p.normal_stiffness, damping_ratio_from_restitution(p.restitution),
              p.tangential_stiffness_ratio, p.limit_damping};
    }
  };

  static NormalForce force(const Pair& p, const ContactGeometry& g) {
    const double delta = g.overlap();
    NormalForce f{p.kn * delta, 2.0 * p.zeta * std::sqrt(p.kn * g.m_eff) * g.overlap_rate};
    if (p.limit_damping && f.total() < 0.0) f.damping = -f.elastic;
    return f;
  }
  static double elastic_energy(const Pair& p, const ContactGeometry& g) {
    const double delta = g.overlap();
    return 0.5 * p.kn * delta * delta;
  }
  // Stiffness of the tangential spring this contact carries (Cundall–Strack).
  static double tangential_stiffness(const Pair& p, const ContactGeometry&) { return p.kt_ratio * p.kn; }
  // Contact stiffness dF/dδ, for the time-step criterion.
  static double stiffness(const Pair& p, double /*overlap*/, double /*r_eff*/) { return p.kn; }
  static double damping_ratio(const Pair& p) { return p.zeta; }
};

}  // namespace sable
