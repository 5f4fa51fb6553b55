// The walls' resultants of a step, summed over the ranks in the next step's verdict reduction
// instead of in a meeting of their own. A scene in which no wall's motion depends on its
// resultant (no load control) reads them only in the walls' work, which can wait a step, and
// between calls of Simulation::advance, which settles them first: the ranks then meet once a
// step instead of twice, and the same bits come out (each wall's work gets the same terms in the
// same order; docs/ARCHITECTURE.md, "The step").
#pragma once

#include <span>
#include <vector>

#include "sable/core/exact_sum.hpp"
#include "sable/core/vec3.hpp"
#include "sable/sim/forces.hpp"
#include "sable/sim/system.hpp"

namespace sable {

class DeferredWallSum {
 public:
  // Whether `sys` may defer: none of its walls moves under load control.
  static bool allowed(const System& sys);

  bool pending() const { return pending_; }
  // This rank's resultants of the step just computed, and the walls' velocities during it.
  void hold(const System& sys, WallResultants resultants);
  // The held sums, forces then torques, to be summed over the ranks in place (empty when none is held).
  std::span<ExactSum3> sums() { return pending_ ? std::span<ExactSum3>(sums_) : std::span<ExactSum3>(); }
  // Once sums() holds the totals: the walls' resultants, and the second half of their work over
  // the held step, with the velocities they had in it.
  void apply(System& sys, double dt);
  // The sum in a reduction of its own, then apply (the end of Simulation::advance).
  void settle(System& sys, double dt);

 private:
  std::vector<ExactSum3> sums_;
  std::vector<Vec3> velocity_;
  bool pending_ = false;
};

}  // namespace sable
