// The ranks of a run that share this node's memory, and a window of it that each of them holds a
// segment of (MPI-3: MPI_Comm_split_type and MPI_Win_allocate_shared), for the transports that
// copy through it (parallel/node_channels.hpp, parallel/node_verdict.hpp).
//
// Both are freed by collective calls, as every rank's run ends alike. While an exception unwinds
// (one rank's failure, which ends the job with MPI_Abort: app/main.cpp) they are left to the
// process's end rather than wait for ranks that will not come.
#pragma once

#include <mpi.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "sable/parallel/comm.hpp"

namespace sable {

// What two ranks write stays on separate cache lines (no line shared between writers).
inline constexpr std::size_t kCacheLine = 64;
inline constexpr std::size_t whole_lines(std::size_t bytes) { return (bytes + kCacheLine - 1) / kCacheLine * kCacheLine; }

// A counter in shared memory that one rank publishes with release and others read with acquire
// (an aligned 64-bit word: lock-free, so the same between processes as between threads).
inline std::atomic_ref<std::uint64_t> shared_word(std::byte* at) {
  return std::atomic_ref<std::uint64_t>(*reinterpret_cast<std::uint64_t*>(at));
}

// Polls until ready() is true. With `yield` (the node's ranks share cores: NodeGroup::waits_yield),
// after kPollsBeforeYield polls in vain each poll yields the core: a spinning rank would otherwise
// burn the time slice of the rank it waits for (the oversubscribed tests). Without, it never
// yields, as MPI's own polling does not: a yield would help none of the ranks, and on a core that
// also runs another program it would hand that program the rest of its time slice (milliseconds)
// at every wait.
inline constexpr std::size_t kPollsBeforeYield = 256;
template <class Ready>
void poll_until(Ready&& ready, bool yield) {
  for (std::size_t polls = 0; !ready(); ++polls)
    if (yield && polls >= kPollsBeforeYield) std::this_thread::yield();
}

class NodeGroup {
 public:
  NodeGroup() = default;
  explicit NodeGroup(const Comm& comm);  // collective over comm
  NodeGroup(NodeGroup&& o) noexcept;
  NodeGroup& operator=(NodeGroup&& o) noexcept;
  NodeGroup(const NodeGroup&) = delete;
  NodeGroup& operator=(const NodeGroup&) = delete;
  ~NodeGroup();

  bool set_up() const { return node_ != MPI_COMM_NULL; }
  MPI_Comm raw() const { return node_; }
  int size() const;
  // Rank r of comm on this node: its rank here, or -1 if it is on another node.
  int rank_of(int r) const { return node_rank_[static_cast<std::size_t>(r)]; }
  bool holds(int r) const { return static_cast<std::size_t>(r) < node_rank_.size() && rank_of(r) >= 0; }
  // Whether the group's waits yield (poll_until): unless every rank of the node has a core for
  // each of its threads, as their CPU sets tell.
  bool waits_yield() const { return waits_yield_; }

 private:
  void release() noexcept;
  MPI_Comm node_ = MPI_COMM_NULL;
  std::vector<int> node_rank_;
  bool waits_yield_ = true;
};

class SharedWindow {
 public:
  SharedWindow() = default;
  // Collective over the group: this rank's segment of `bytes` (each segment on its owner's memory).
  SharedWindow(const NodeGroup& group, std::size_t bytes);
  SharedWindow(SharedWindow&& o) noexcept;
  SharedWindow& operator=(SharedWindow&& o) noexcept;
  SharedWindow(const SharedWindow&) = delete;
  SharedWindow& operator=(const SharedWindow&) = delete;
  ~SharedWindow();

  std::byte* mine() const { return mine_; }
  // The segment of the group's rank `node_rank`.
  std::byte* of(int node_rank) const;
  // Collective over the group: what each rank wrote to its segment so far is seen by all.
  void settle(const NodeGroup& group) const;

 private:
  void release() noexcept;
  MPI_Win window_ = MPI_WIN_NULL;
  std::byte* mine_ = nullptr;
};

}  // namespace sable
