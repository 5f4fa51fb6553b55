// COH3: constant cohesion, seed eq. 6: F_coh = −F° while the bond exists (D_n < D°, seed §3.2).
#pragma once

#include <array>
#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"
#include "sable/laws/shared_parameters.hpp"

namespace sable {

struct ConstantCohesion {
  static constexpr const char* name = "constant";
  static constexpr std::array parameters{kCohesionForceParameter, kCohesionDistanceParameter};
  static constexpr int state_size = 0;
  struct Pair {
    double f0 = 0.0;  // N
    double d0 = 0.0;  // m
    static Pair from(const PairProperties& p) { return {p.cohesion_force, p.cohesion_distance}; }
  };
  static double range(const Pair& p) { return p.d0; }
  static double force(const Pair& p, const ContactGeometry& g, double*) { return g.gap < p.d0 ? p.f0 : 0.0; }
  static void flip(double*) {}
};

}  // namespace sable
