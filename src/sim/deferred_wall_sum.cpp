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
  const std::size_t nw = sys.walls.size();
  if (resultants.force.size() != nw || resultants.torque.size() != nw)
    throw std::logic_error("DeferredWallSum::hold: one force and one torque per wall expected");
  sums_ = std::move(resultants.force);
  sums_.insert(sums_.end(), resultants.torque.begin(), resultants.torque.end());
  velocity_.resize(nw);
  for (std::size_t w = 0; w < nw; ++w) velocity_[w] = sys.walls[w].velocity;
  pending_ = true;
}

void DeferredWallSum::apply(System& sys, double dt) {
  if (!pending_) return;
  const std::size_t nw = sys.walls.size();
  for (std::size_t w = 0; w < nw; ++w) {
    Wall& wall = sys.walls[w];
    wall.force = sums_[w].value();
    wall.torque = sums_[nw + w].value();
    wall.work -= half_step_work(wall.force, velocity_[w], dt);
  }
  pending_ = false;
}

void DeferredWallSum::settle(System& sys, double dt) {
  if (!pending_) return;
  sys.comm.sum(std::span<ExactSum3>(sums_));
  apply(sys, dt);
}

}  // namespace sable
