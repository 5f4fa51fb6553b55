// Balancing the ranks by their measured speeds. The partition gives each rank its share of the
// work (grains + contacts), but a rank's seconds per unit of work vary: on a shared host one core
// computed 20–40 % slower than the other for whole seconds (docs/performance.md, session 20), and
// ranks that meet every step then move at the slower one's pace. As LAMMPS' `fix balance ...
// weight time` and the threads' shares (neighbor/colored_traversal.hpp), the work is dealt out
// again in proportion to the speeds, when what the imbalance costs outweighs what a repartition
// does. A rank's pace is the median of its steps' own computing (Simulation::balance_by_speed).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace sable {

struct SpeedBalanceSettings {
  // Steps between two looks at the ranks' speeds (0: never); a look is one MPI_Allgather of two
  // numbers. Measured windows of 500 steps (0.1–0.15 s of the 2-core weak case) showed the
  // slower core's lead lasting many windows (docs/performance.md, session 20).
  std::int64_t every = 0;
  // Repartition only past this imbalance of the ranks' paces (slowest over the mean): below it,
  // the window's noise (±3–5 % between windows of one core) would move the cut back and forth.
  double threshold = 1.05;
};

struct SpeedVerdict {
  double imbalance = 1.0;      // the slowest pace over the mean
  double waited = 0.0;         // seconds a rank waited for the slowest in the window, on average
  bool repartition = false;
  std::vector<double> shares;  // each rank's fraction of the work, in proportion to its speed
};

// From each rank's pace (seconds of its own computing a step, the window's median) and work (every
// rank passes the same vectors) over a window of `steps`: repartition when the imbalance exceeds
// `threshold` and the wait it made, (slowest − mean pace) × steps, exceeds `cost`, what the last
// repartition took (so that one pays for itself within a window). A rank's share is its speed
// (work per second of pace) over the sum, each speed counted within [1/2, 2] times the ranks' mean
// speed so that one noisy window cannot starve a rank. No repartition when any rank measured
// nothing.
SpeedVerdict judge_speeds(std::span<const double> pace, std::span<const double> work, double steps, double threshold,
                          double cost);

}  // namespace sable
