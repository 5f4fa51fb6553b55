#include "sable/io/snapshot_compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "sable/io/checkpoint.hpp"

namespace sable {

namespace {

template <class T>
double component_difference(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, Vec3>)
    return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
  else
    return std::abs(static_cast<double>(a) - static_cast<double>(b));
}

std::vector<std::uint32_t> by_id(const ParticleStore& p) {
  std::vector<std::uint32_t> order(p.size());
  for (std::uint32_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&p](std::uint32_t x, std::uint32_t y) { return p.id[x] < p.id[y]; });
  return order;
}

}  // namespace

SnapshotComparison compare_snapshots(const std::string& a, const std::string& b) {
  const Comm self = Comm::self();
  Checkpoint ca = read_checkpoint(a, self, "compare"), cb = read_checkpoint(b, self, "compare");
  ca.particles.permute(by_id(ca.particles));
  cb.particles.permute(by_id(cb.particles));
  SnapshotComparison out;
  out.grains = ca.particles.size();
  out.same_grains = ca.particles.id == cb.particles.id;
  if (!out.same_grains) return out;
  // Walk the fields of both stores side by side (the same list, in the same order).
  std::vector<FieldDifference> diffs;
  ca.particles.for_each_field([&](const FieldInfo& info, const auto& field) {
    if (!info.saved) return;
    FieldDifference d{std::string(info.name), 0, 0.0};
    cb.particles.for_each_field([&](const FieldInfo& other, const auto& field_b) {
      if constexpr (std::is_same_v<std::decay_t<decltype(field)>, std::decay_t<decltype(field_b)>>) {
        if (other.name != info.name) return;
        for (std::size_t i = 0; i < field.size(); ++i) {
          if (std::memcmp(&field[i], &field_b[i], sizeof(field[i])) == 0) continue;
          ++d.grains_differing;
          d.largest = std::max(d.largest, component_difference(field[i], field_b[i]));
        }
      }
    });
    if (d.grains_differing > 0) diffs.push_back(d);
  });
  out.differences = diffs;
  return out;
}

}  // namespace sable
