// The ranks of a run that share this node's memory, and a window of it that each of them holds a
// segment of (MPI-3: MPI_Comm_split_type and MPI_Win_allocate_shared), for the transports that
// copy through it (parallel/node_channels.hpp, parallel/node_verdict.hpp).
//
// Both are freed by collective calls, as every rank's run ends alike. While an exception unwinds
// (one rank's failure, which ends the job with MPI_Abort: app/main.cpp) they are left to the
// process's end rather than wait for ranks that will not come.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <vector>

#include "sable/parallel/comm.hpp"

namespace sable {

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

 private:
  void release() noexcept;
  MPI_Comm node_ = MPI_COMM_NULL;
  std::vector<int> node_rank_;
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
