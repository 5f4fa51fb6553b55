// What every contact law sees of one contact: the geometry and kinematics of two bodies,
// computed once per pair by the kernel and handed to each law by const reference.
#pragma once

#include "sable/core/vec3.hpp"

namespace sable {

struct ContactGeometry {
  Vec3 normal;                 // unit vector from body j to body i
  double gap = 0.0;            // D_n = |x_i − x_j| − R_i − R_j (m); negative in contact
  double r_eff = 0.0;          // R* = R1 R2 / (R1 + R2) (m); R_i for a wall
  double r_small = 0.0;        // the smaller radius (m)
  double r_large = 0.0;        // the larger radius (m); used by the capillary law
  double m_eff = 0.0;          // m* = m1 m2 / (m1 + m2) (kg); m_i for a wall
  double inv_tangential_mass = 0.0;  // 1/m_t = 1/m1 + 1/m2 + R1²/I1 + R2²/I2 (1/kg)
  double overlap_rate = 0.0;   // dδ/dt = −dD_n/dt (m/s); positive while approaching
  Vec3 tangential_velocity;    // sliding velocity of i relative to j at the contact point (m/s)
  double water_offered = 0.0;  // water the two grains offer a new liquid bridge (m³); laws holding water only

  double overlap() const { return -gap; }
  bool touching() const { return gap < 0.0; }
};

// The normal part of a contact force, positive when repulsive (N).
struct NormalForce {
  double elastic = 0.0;
  double damping = 0.0;
  double total() const { return elastic + damping; }
};

}  // namespace sable
