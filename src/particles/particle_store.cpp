#include "sable/particles/particle_store.hpp"

#include <numbers>
#include <type_traits>

namespace sable {

std::size_t ParticleStore::add(std::int64_t gid, std::int32_t mat, double r, double density,
                               const Vec3& x, const Vec3& v, const Vec3& w) {
  const std::size_t i = size();
  resize(i + 1);
  const double m = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  id[i] = gid;
  material[i] = mat;
  radius[i] = r;
  inv_mass[i] = 1.0 / m;
  inv_inertia[i] = 1.0 / (0.4 * m * r * r);
  position[i] = x;
  position_at_build[i] = x;
  velocity[i] = v;
  angular_velocity[i] = w;
  n_owned_ = size();
  return i;
}

void ParticleStore::resize(std::size_t n) {
  for_each_field([n](const FieldInfo&, auto& field) { field.resize(n); });
  if (n_owned_ > n) n_owned_ = n;
}

void ParticleStore::shrink_to_fit() {
  for_each_field([](const FieldInfo&, auto& field) { field.shrink_to_fit(); });
}

void ParticleStore::permute(std::span<const std::uint32_t> order) {
  for_each_field([order](const FieldInfo&, auto& field) {
    auto old = field;
    field.resize(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) field[k] = old[order[k]];
  });
}

std::size_t ParticleStore::bytes_per_grain() {
  std::size_t bytes = 0;
  ParticleStore().for_each_field(
      [&](const FieldInfo&, const auto& field) { bytes += sizeof(typename std::decay_t<decltype(field)>::value_type); });
  return bytes;
}

}  // namespace sable
