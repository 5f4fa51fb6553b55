#include "sable/shear/split_box.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sable/core/exact_sum.hpp"

namespace sable {

double SplitBox::section() const { return std::numbers::pi * radius * radius; }

SplitBox add_split_box(System& sys, const SplitBoxSpec& spec, double lid_z) {
  SplitBox box;
  box.radius = 0.5 * spec.diameter;
  box.height = spec.height;
  box.split_gap = spec.split_gap;
  auto add = [&](const char* name, WallShape shape) {
    Wall w;
    w.name = name;
    w.shape = shape;
    w.material = spec.material;
    sys.walls.push_back(w);
    return sys.walls.size() - 1;
  };
  const Vec3 z{0, 0, 1};
  box.bottom = add("bottom", Plane{{0, 0, 0}, z});
  // The lower ring reaches below the plate so that no grain sees its lower edge.
  box.lower_ring = add("lower_ring", Cylinder{{0, 0, 0}, z, box.radius, -spec.ring_thickness, spec.height,
                                              spec.ring_thickness});
  // Parked above the box until the split is placed.
  box.upper_ring = add("upper_ring", Cylinder{{0, 0, 0}, z, box.radius, spec.height, spec.height + spec.ring_thickness,
                                              spec.ring_thickness});
  box.lid = add("lid", Plane{{0, 0, lid_z}, {0, 0, -1}});
  return box;
}

void place_split(System& sys, const SplitBox& box, double z) {
  auto& lower = std::get<Cylinder>(sys.walls[box.lower_ring].shape);
  auto& upper = std::get<Cylinder>(sys.walls[box.upper_ring].shape);
  lower.hi = z - 0.5 * box.split_gap;
  upper.lo = z + 0.5 * box.split_gap;
  upper.hi = box.height;
}

BoxReadings read_box(const System& sys, const SplitBox& box) {
  const Wall& bottom = sys.walls[box.bottom];
  const Wall& lower = sys.walls[box.lower_ring];
  const Wall& upper = sys.walls[box.upper_ring];
  const Wall& lid = sys.walls[box.lid];
  BoxReadings r;
  r.shear_displacement = bottom.displacement.x;
  r.shear_force_upper = upper.force.x + lid.force.x;
  r.shear_force_lower = -(bottom.force.x + lower.force.x);
  r.lid_force = lid.force.z;
  const double lid_z = std::get<Plane>(lid.shape).point.z + lid.displacement.z;
  const double plate_z = std::get<Plane>(bottom.shape).point.z + bottom.displacement.z;
  r.height = lid_z - plate_z;
  r.lid_velocity = lid.velocity.z;
  return r;
}

double solid_fraction(const System& sys, const SplitBox& box) {
  const auto& p = sys.particles;
  ExactSum v;
  for (std::size_t i = 0; i < p.owned(); ++i) v.add(4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3));
  ExactSum all[] = {v};
  sys.comm.sum(std::span<ExactSum>(all));  // grains of every rank
  v = all[0];
  const double h = read_box(sys, box).height;
  return h > 0.0 ? v.value() / (box.section() * h) : 0.0;
}

double overlap_area(double radius, double offset) {
  const double d = std::min(std::abs(offset), 2.0 * radius);
  return 2.0 * radius * radius * std::acos(d / (2.0 * radius)) - 0.5 * d * std::sqrt(4.0 * radius * radius - d * d);
}

}  // namespace sable
