// How a simulation shares its work among ranks and threads: what a scene's `parallel` section
// sets (docs/scene-reference.md). None of it changes a bit of any result.
#pragma once

#include "sable/sim/speed_balance.hpp"

namespace sable {

struct ParallelSettings {
  double rebalance_threshold = 1.2;  // repartition at a rebuild when max/mean rank work exceeds it
  int block_edge = 0;                // cells per edge of the partition's blocks; 0: partition_block_edge chooses
  SpeedBalanceSettings speed_balance;  // repartitioning by the ranks' measured speeds
  // The every-step ghost update between ranks of one node through shared memory (Halo).
  bool node_channels = true;
  // The threads of the plain steps kept in one parallel region between their passes, when each
  // has a core of its own and may spin (core/thread_team.hpp); false: a region per pass.
  bool thread_team = true;
};

}  // namespace sable
