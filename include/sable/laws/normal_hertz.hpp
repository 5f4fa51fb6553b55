// CTC1: Hertz, F_el = (4/3) E* √R* δ^{3/2} (seed eq. 2; Johnson 1985, §4.2), with the dashpot of
// Tsuji et al. (1992) in the form LIGGGHTS uses (src/normal_model_hertz.h, physics.md):
//   S_n = 2 E* √(R* δ),  c = 2 √(5/6) β √(S_n m*),  β = −ln e / √(ln² e + π²).
// The restitution this gives is close to, not exactly, the prescribed e; the measured deviation is
// listed in docs/validation.md (tests/laws/normal_hertz_test.cpp measures it).
#pragma once

#include <array>
#include <cmath>

#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"
#include "sable/laws/restitution.hpp"
#include "sable/laws/shared_parameters.hpp"

namespace sable {

struct HertzSpring {
  static constexpr const char* name = "hertz";
  static constexpr std::array parameters{kRestitutionParameter, kLimitDampingParameter};

  struct Pair {
    double e_star = 0.0;   // Pa
    double g_star = 0.0;   // Pa
    double beta = 0.0;     // Tsuji damping factor, = ζ of the linear law for the same e
    bool limit_damping = false;
    static Pair from(const PairProperties& p) {
      return {p.effective_young, p.effective_shear, damping_ratio_from_restitution(p.restitution),
              p.limit_damping};
    }
  };

  static NormalForce force(const Pair& p, const ContactGeometry& g) {
    const double delta = g.overlap();
    const double a = std::sqrt(g.r_eff * delta);  // contact radius
    const double sn = 2.0 * p.e_star * a;
    NormalForce f{(2.0 / 3.0) * sn * delta,
                  2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(sn * g.m_eff) * g.overlap_rate};
    if (p.limit_damping && f.total() < 0.0) f.damping = -f.elastic;
    return f;
  }
  static double elastic_energy(const Pair& p, const ContactGeometry& g) {
    const double delta = g.overlap();
    return (8.0 / 15.0) * p.e_star * std::sqrt(g.r_eff) * delta * delta * std::sqrt(delta);
  }
  // Mindlin (1949): k_t = 8 G* √(R* δ) (physics.md, Cundall–Strack / Mindlin).
  static double tangential_stiffness(const Pair& p, const ContactGeometry& g) {
    return 8.0 * p.g_star * std::sqrt(g.r_eff * g.overlap());
  }
  static double stiffness(const Pair& p, double overlap, double r_eff) {
    return 2.0 * p.e_star * std::sqrt(r_eff * overlap);
  }
  static double damping_ratio(const Pair& p) { return p.beta; }
};

}  // namespace sable
