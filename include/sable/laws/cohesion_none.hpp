// Dry contacts: no cohesion. The kernel compiled with this law evaluates none at all.
#pragma once

#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"

namespace sable {

struct NoCohesion {
  static constexpr const char* name = "none";
  static constexpr int state_size = 0;
  struct Pair {
    static Pair from(const PairProperties&) { return {}; }
  };
  static double range(const Pair&) { return 0.0; }
  static double force(const Pair&, const ContactGeometry&, double*) { return 0.0; }
  static void flip(double*) {}
};

}  // namespace sable
