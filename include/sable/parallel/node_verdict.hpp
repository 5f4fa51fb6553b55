// The step's verdict (Comm::any_bits_and_max: the flags every rank must answer alike, the fastest
// grain's speed, the walls' held sums) through the node's shared memory, when every rank of the
// run shares one node: each rank writes its record into its own segment and publishes the round's
// number; each reads the others' records as they come and merges them into its own (max and exact
// sums: the same bits in any order). Ranks on several nodes, or more than kMostRanks, use MPI's
// reduction: each rank reads every other's record, which grows with the ranks, where MPI's tree
// grows with their logarithm. Measured on 2 ranks only (this host's 2 cores); 16 is where 15
// records of 13 cache lines a rank may still beat a tree's 4 rounds, not a measured bound.
//
// Why: the verdict is the step's one meeting of the ranks. On the 2-core weak case MPI's reduction
// of its 99 words took 3.7–6 µs a step past the moment both ranks were in (1.3 µs in a loop of its
// own: the force phase leaves MPI's state out of the caches), of a ~230 µs step
// (docs/performance.md, session 23).
//
// Two records a rank, by the round's parity: a rank writes round k + 2 after round k + 1, for
// which every rank published only once it had read the round-k records; so no record is
// overwritten before all have read it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sable/parallel/comm.hpp"
#include "sable/parallel/shared_window.hpp"

namespace sable {

class NodeVerdict {
 public:
  static constexpr int kMostRanks = 16;

  NodeVerdict() = default;
  // Collective over comm. max_sums: the most ExactSum3 a verdict carries (a larger one goes by
  // MPI, on every rank alike). use: false keeps MPI's reduction (parallel.node_channels: false).
  NodeVerdict(const Comm& comm, std::size_t max_sums, bool use = true);
  NodeVerdict(NodeVerdict&&) noexcept = default;
  NodeVerdict& operator=(NodeVerdict&& o) noexcept;  // frees the old window before its group

  bool through_shared_memory() const { return record_words_ > 0; }
  // Comm::any_bits_and_max, the same bits.
  Comm::BitsAndMax any_bits_and_max(unsigned bits, double value, std::span<ExactSum3> sums = {});

 private:
  Comm comm_ = Comm::self();
  NodeGroup group_;
  SharedWindow window_;
  std::size_t max_sums_ = 0;
  std::size_t record_words_ = 0;  // the words of a record slot (0: MPI's reduction)
  std::uint64_t round_ = 0;
  std::vector<std::byte*> segments_;    // per rank of comm: its segment
  std::vector<std::uint64_t> merged_;   // this round's records merged (kept: a step allocates nothing)
};

}  // namespace sable
