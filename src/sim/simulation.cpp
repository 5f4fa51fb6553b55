#include "sable/sim/simulation.hpp"

#include "sable/sim/forces.hpp"
#include "sable/sim/integrator.hpp"

namespace sable {

Simulation::Simulation(System sys, double skin) : sys_(std::move(sys)), nb_(sys_, skin) {}

void Simulation::forces() {
  {
    auto t = timer_.time(Phase::pair_forces);
    clear_and_apply_gravity(sys_);
    compute_pair_forces(sys_, nb_);
  }
  auto t = timer_.time(Phase::wall_forces);
  compute_wall_forces(sys_, nb_);
  finish_contact_counts(sys_);
}

void Simulation::setup() {
  {
    auto t = timer_.time(Phase::neighbor);
    nb_.rebuild(sys_);
  }
  forces();
}

void Simulation::step() {
  const double dt = sys_.dt;
  {
    auto t = timer_.time(Phase::integrate);
    kick(sys_, 0.5 * dt);
    drift(sys_, dt, stage_time());
  }
  {
    auto t = timer_.time(Phase::neighbor);
    if (nb_.rebuild_due(sys_)) nb_.rebuild(sys_);
  }
  forces();
  {
    auto t = timer_.time(Phase::integrate);
    wall_work_after_forces(sys_, dt);
    kick(sys_, 0.5 * dt);
  }
  sys_.time += dt;
  ++sys_.step;
}

}  // namespace sable
