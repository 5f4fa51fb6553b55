// Frictionless contacts.
#pragma once

#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"

namespace sable {

struct NoFriction {
  static constexpr const char* name = "none";
  static constexpr int state_size = 0;
  struct Pair {
    static Pair from(const PairProperties&) { return {}; }
  };
  // bound: μ-free normal load; kt: the normal law's tangential stiffness (unused here).
  static Vec3 force(const Pair&, const ContactGeometry&, double /*bound*/, double /*kt*/, double /*dt*/,
                    double*) {
    return {};
  }
  static double elastic_energy(const Pair&, double /*kt*/, const double*) { return 0.0; }
  static void flip(double*) {}
};

}  // namespace sable
