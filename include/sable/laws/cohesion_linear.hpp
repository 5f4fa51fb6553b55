// COH2: cohesion linear in the gap, seed eq. 5: F_coh = (F°/D°) D_n − F° for 0 ≤ D_n ≤ D°
// (attraction F°(1 − D/D°)), held at F° in contact; the bond exists while D_n < D°, which is both
// the formation and the rupture distance (seed §3.2), so the law needs no history.
#pragma once

#include <array>
#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"
#include "sable/laws/shared_parameters.hpp"

namespace sable {

struct LinearCohesion {
  static constexpr const char* name = "linear";
  static constexpr std::array parameters{kCohesionForceParameter, kCohesionDistanceParameter};
  static constexpr int state_size = 0;
  struct Pair {
    double f0 = 0.0;  // N
    double d0 = 0.0;  // m
    static Pair from(const PairProperties& p) { return {p.cohesion_force, p.cohesion_distance}; }
  };
  static double range(const Pair& p) { return p.d0; }
  static double force(const Pair& p, const ContactGeometry& g, double*) {
    if (g.gap >= p.d0) return 0.0;
    if (g.gap <= 0.0) return p.f0;
    return p.f0 * (1.0 - g.gap / p.d0);
  }
  static void flip(double*) {}
};

}  // namespace sable
