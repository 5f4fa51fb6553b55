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
  if (s < c.lo || s > c.hi) return {};
  const Vec3 radial = d - s * c.axis;
  const double rho = norm(radial);
  // On the axis itself any direction is radial; the gap R − r is then far from contact anyway.
  const Vec3 inward = rho > 0.0 ? (-1.0 / rho) * radial : Vec3{};
  return {c.radius - rho - r, inward, rho > 0.0};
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
