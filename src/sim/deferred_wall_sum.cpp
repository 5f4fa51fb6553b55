#include "sable/sim/deferred_wall_sum.hpp"

#include <stdexcept>
#include <variant>

#include "sable/sim/integrator.hpp"

namespace sable {

bool DeferredWallSum::allowed(const System& sys) {
  for (const Wall& w : sys.walls)
    if (std::holds_alternative<LoadControl>(w.motion)) return false;
  return true;
}

void DeferredWallSum::hold(const System& sys, WallResultants resultants) {
  if (pending_) throw std::logic_error("DeferredWallSum::hold: the previous step's sum is still pending");
  sums_ = forces_then_torques(sys, std::move(resultants));
  velocity_.resize(sys.walls.size());
  for (std::size_t w = 0; w < sys.walls.size(); ++w) velocity_[w] = sys.walls[w].velocity;
  pending_ = true;
}

void DeferredWallSum::apply(System& sys, double dt) {
  if (!pending_) return;
  set_wall_resultants(sys, sums_);
  for (std::size_t w = 0; w < sys.walls.size(); ++w)
    sys.walls[w].work -= half_step_work(sys.walls[w].force, velocity_[w], dt);
  pending_ = false;
}

void DeferredWallSum::settle(System& sys, double dt) {
  if (!pending_) return;
  sys.comm.sum(std::span<ExactSum3>(sums_));
  apply(sys, dt);
}

}  // namespace sable
