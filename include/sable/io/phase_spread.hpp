// Each phase's time over the ranks, least, mean and most, as LAMMPS' timing breakdown gives them:
// where the most is well above the mean, the ranks' work (or the host's share of their cores)
// differs, and the others wait for the slowest at the step's next meeting (docs/performance.md).
#pragma once

#include "sable/parallel/comm.hpp"
#include "sable/sim/phase_timer.hpp"

namespace sable {

struct PhaseSpread {
  int ranks = 1;
  PhaseTimer least, mean, most;  // s, of each phase over the ranks
};

// Collective: every rank passes its own timer and gets the same spread.
PhaseSpread phase_spread(const Comm& comm, const PhaseTimer& mine);

}  // namespace sable
