// The deepest contact overlap of a force evaluation relative to its grain's radius, over the
// owned grains, and that grain (the smallest id among equals): what the guard warns of
// (guard.overlap_warning, sim/step_guard.hpp). Each thread keeps its own while the contacts are
// added and the threads' are merged after; a maximum, so the same for any thread count. It takes
// the place of a per-grain field that every contact read and wrote (docs/performance.md).
#pragma once

#include <cstdint>
#include <limits>

#include "sable/particles/particle_store.hpp"

namespace sable {

struct DeepestOverlap {
  static constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  double ratio = 0.0;        // overlap / radius
  std::int64_t id = kNone;  // global id of the grain, kNone if no contact was offered

  // Grain i touches with `overlap` (m); ghosts are their owner's to count. A NaN is passed over.
  void offer(const ParticleStore& p, std::uint32_t i, double overlap) {
    if (!p.is_owned(i)) return;
    offer(overlap / p.radius[i], p.id[i]);
  }
  void offer(double r, std::int64_t gid) {
    if (!(r >= ratio)) return;
    if (r > ratio || gid < id) {
      ratio = r;
      id = gid;
    }
  }
  void merge(const DeepestOverlap& o) {
    if (o.id != kNone) offer(o.ratio, o.id);
  }
};

}  // namespace sable
