#include "sable/walls/wall.hpp"

#include <algorithm>
#include <cmath>

namespace sable {

WallContact wall_contact(const WallShape& shape, const Vec3& shift, const Vec3& x, double r) {
  if (const auto* p = std::get_if<Plane>(&shape)) {
    const double dist = dot(x - (p->point + shift), p->normal);
    return {dist - r, p->normal, true};
  }
  const auto& c = std::get<Cylinder>(shape);
  const Vec3 d = x - (c.point + shift);
  const double s = dot(d, c.axis);
  const Vec3 radial = d - s * c.axis;
  const double rho = norm(radial);
  const double inner = c.radius;
  const double outer = c.radius + (c.thickness > 0.0 ? c.thickness : 0.25 * c.radius);
  // The tube's section in the (rho, s) half-plane is the rectangle [inner, outer] × [lo, hi].
  if (s >= c.lo && s <= c.hi && rho < inner) {
    // In front of the inner surface; on the axis itself any direction is radial, and the gap
    // R − r is then far from contact anyway.
    const Vec3 inward = rho > 0.0 ? (-1.0 / rho) * radial : Vec3{};
    return {inner - rho - r, inward, rho > 0.0};
  }
  if (!(rho > 0.0)) return {};  // on the axis beyond the ends: far from the tube
  const Vec3 out_dir = (1.0 / rho) * radial;
  if (s >= c.lo && s <= c.hi && rho <= outer) {
    // Centre inside the tube's material (a deep penetration): leave by the nearest face.
    const double to_inner = rho - inner, to_outer = outer - rho, to_lo = s - c.lo, to_hi = c.hi - s;
    const double m = std::min({to_inner, to_outer, to_lo, to_hi});
    if (m == to_inner) return {-to_inner - r, -1.0 * out_dir, true};
    if (m == to_lo) return {-to_lo - r, -1.0 * c.axis, true};
    if (m == to_hi) return {-to_hi - r, c.axis, true};
    return {-to_outer - r, out_dir, true};
  }
  // Outside the rectangle: the nearest point is on an end face, the outer surface or an edge.
  const double dr = rho - std::clamp(rho, inner, outer);
  const double ds = s - std::clamp(s, c.lo, c.hi);
  const double dist = std::sqrt(dr * dr + ds * ds);
  return {dist - r, (1.0 / dist) * (dr * out_dir + ds * c.axis), true};
}

Vec3 VelocityProfile::at(double t) const {
  if (times.empty()) return {};
  if (t <= times.front()) return values.front();
  if (t >= times.back()) return values.back();
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times.begin());
  const double f = (t - times[k - 1]) / (times[k] - times[k - 1]);
  return values[k - 1] + f * (values[k] - values[k - 1]);
}

Vec3 Wall::reference_point() const {
  return std::visit([this](const auto& s) { return s.point + displacement; }, shape);
}

}  // namespace sable
