// Time stepping as an explicit sequence of named, timed phases:
//   kick(dt/2) → drift(dt) → [neighbor rebuild if due] → forces (gravity, pairs, walls) → kick(dt/2)
#pragma once

#include "sable/sim/neighbor_search.hpp"
#include "sable/sim/phase_timer.hpp"
#include "sable/sim/system.hpp"

namespace sable {

class Simulation {
 public:
  Simulation(System sys, double skin);

  // Builds the lists and the forces of the initial state; called once before the first step.
  void setup();
  void step();
  // Resets the clock of prescribed wall motions (a new stage starts).
  void start_stage() { stage_start_ = sys_.time; }
  double stage_time() const { return sys_.time - stage_start_; }

  System& system() { return sys_; }
  const System& system() const { return sys_; }
  NeighborSearch& neighbors() { return nb_; }
  const NeighborSearch& neighbors() const { return nb_; }
  PhaseTimer& timer() { return timer_; }
  const PhaseTimer& timer() const { return timer_; }

 private:
  void forces();

  System sys_;
  NeighborSearch nb_;
  PhaseTimer timer_;
  double stage_start_ = 0.0;
};

}  // namespace sable
