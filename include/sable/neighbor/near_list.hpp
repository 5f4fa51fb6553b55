// The entries of a half Verlet list that can touch before the grains have moved far: those whose
// gap |x_i − x_j| − R_i − R_j was below a margin when the list was filtered. While every grain
// has moved less than half the margin since, no other entry can touch, so a kernel that acts on
// touching pairs only (the dry laws) runs over these rows instead of the whole list. In a settled
// packing at the 0.3 mm skin some 40 % of the list's entries are near misses, each a partner load
// and a branch that cannot be predicted (docs/performance.md, "A near list inside the Verlet
// list"). This is the Verlet list's own idea once more, inside it: a short list with a small skin
// of its own, filtered from the long one instead of searched from the cells.
//
// The filtered rows keep the list's order, so a grain gets its contributions in the order the
// whole list gives them: the same bits. An entry left out is not touching at the filter and stays
// apart until the next filter; the full traversal that precedes every filter has forgotten its
// history, as the whole list would have at its first evaluation apart.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sable/core/thread_team.hpp"
#include "sable/neighbor/verlet_list.hpp"
#include "sable/particles/particle_store.hpp"

namespace sable {

struct NearList {
  std::vector<std::uint32_t> row_start;  // near entries of particle i: [row_start[i], row_start[i+1])
  std::vector<std::uint32_t> entry;      // the Verlet list's entry k of the pair (its history)
};

// A near list with the Verlet list whose entries it names, as the traversal reads them.
struct NearRows {
  const PairList& pairs;
  const NearList& near;
};

// The entries of `list` whose gap is below `margin` (m), at the particles' current positions; the
// threads are the team's when it is running (core/thread_team.hpp).
NearList filter_near(const PairList& list, const ParticleStore& p, double margin, ThreadTeam* team = nullptr);

// A near list and when it may stand in for the whole list: after a filter, for as long as every
// grain (owned or ghost) has moved less than margin / 2 in all. The stepping loop says how far
// the grains may have moved before each force evaluation (moved); an evaluation nobody said that
// of (a second one at the same step, a test that moved grains by hand) uses the whole list.
//
// The margin is chosen at each filter: small, for a short list, but large enough to last
// kLastingSteps at the speed of the last step, for filters (each after a pass over the whole
// list) to stay rare; within [least, most]. Measured on the peer cases (docs/performance.md):
// 0.05 skin gives what a list with no near misses would, 0.25 skin half of it.
class NearPairs {
 public:
  static constexpr double kLastingSteps = 32.0;
  NearPairs() = default;
  // least, most (m): bounds of the margin; most = 0: no near list.
  NearPairs(double least, double most) : least_(least), most_(most) {}

  double margin() const { return margin_; }
  bool enabled() const { return most_ > 0.0; }
  const NearList& list() const { return list_; }
  // Whether the next force evaluation may use the near list.
  bool usable() const { return valid_ && told_ && 2.0 * travel_ < margin_; }
  // No grain moved more than `travel` (m) since the last force evaluation.
  void moved(double travel) {
    travel_ += travel;
    last_step_ = travel;
    told_ = true;
  }
  // A force evaluation happened, with the near list or the whole one.
  void evaluated(bool with_near) {
    told_ = false;
    if (with_near) ++near_evaluations_;
  }
  // Counts since construction: filters made, force evaluations that used a near list.
  std::int64_t filters() const { return filters_; }
  std::int64_t near_evaluations() const { return near_evaluations_; }
  // The whole list was traversed at the current positions; the near list is made from it.
  void filter(const PairList& pairs, const ParticleStore& p, ThreadTeam* team = nullptr) {
    margin_ = std::clamp(2.0 * kLastingSteps * last_step_, least_, most_);
    list_ = filter_near(pairs, p, margin_, team);
    valid_ = true;
    travel_ = 0.0;
    ++filters_;
  }
  // The Verlet list changed (a rebuild): the near list no longer names its entries.
  void invalidate() {
    valid_ = false;
    list_ = NearList{};
  }

 private:
  double least_ = 0.0, most_ = 0.0;  // m
  double margin_ = 0.0;              // m, of the current near list
  NearList list_;
  double travel_ = 0.0;     // m, the most any grain can have moved since the filter
  double last_step_ = 0.0;  // m, the same over the last step
  bool valid_ = false;
  bool told_ = false;
  std::int64_t filters_ = 0, near_evaluations_ = 0;
};

}  // namespace sable
