// Rigid walls: infinite planes and the inner surface of finite cylinders. A wall translates (it
// never rotates) either along a prescribed velocity history or under load control, and collects the
// force and torque the grains exert on it every step, in exact (order-independent) sums.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "sable/core/exact_sum.hpp"
#include "sable/core/vec3.hpp"

namespace sable {

// Grains live on the side the normal points to.
struct Plane {
  Vec3 point;   // m
  Vec3 normal;  // unit
};

// A ring: the solid tube between `radius` and `radius + thickness` over the axial extent [lo, hi]
// measured along the axis from `point`. Grains live inside it and touch its inner surface; a grain
// beyond the axial extent touches its end faces and edges (the split of a shear box), never the
// surface it is not in front of. No end caps: add planes.
struct Cylinder {
  Vec3 point;    // m, on the axis
  Vec3 axis;     // unit
  double radius = 0.0;  // m, inner radius
  double lo = 0.0, hi = 0.0;  // m
  double thickness = 0.0;     // m, radial wall thickness; 0 → radius / 4
};

using WallShape = std::variant<Plane, Cylinder>;

// Contact of a sphere (centre x, radius r) with a wall at offset `shift`: the gap and the unit
// normal pointing from the wall towards the sphere. active = false when the wall cannot touch it.
struct WallContact {
  double gap = 0.0;
  Vec3 normal;
  bool active = false;
};
WallContact wall_contact(const WallShape& shape, const Vec3& shift, const Vec3& x, double r);

// A velocity history: piecewise linear in the stage time through (t, v) knots, constant beyond.
struct VelocityProfile {
  std::vector<double> times;   // s, ascending
  std::vector<Vec3> values;    // m/s
  Vec3 at(double t) const;
  static VelocityProfile constant(const Vec3& v) { return {{0.0}, {v}}; }
};

// Load control: an external force F along `axis` pushes the wall, the grains push back; the wall
// moves along the axis only, as a body of the given mass with optional viscous damping.
struct LoadControl {
  Vec3 axis;            // unit
  double force = 0.0;   // N, external load along axis
  double mass = 0.0;    // kg
  double damping = 0.0; // N s/m
};

using WallMotion = std::variant<VelocityProfile, LoadControl>;

struct Wall {
  std::string name;
  WallShape shape;
  int material = 0;
  WallMotion motion = VelocityProfile::constant({});
  Vec3 displacement;   // m, from the position given in the scene
  Vec3 velocity;       // m/s
  Vec3 shift_at_build; // m, displacement at the last neighbor rebuild
  // Of the current step: force and torque (about the wall's reference point) exerted by the grains.
  Vec3 force;          // N
  Vec3 torque;         // N m
  double work = 0.0;   // J, work done by the wall on the grains since the start

  Vec3 reference_point() const;
};

}  // namespace sable
