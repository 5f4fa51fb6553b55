// Messages between the ranks of one node through shared memory: an MPI-3 shared window in which
// each rank holds, for every rank it sends to, a channel of two slots. The sender copies a message
// into the next slot and publishes its number; the receiver, polling, sees the number, copies the
// message out and says it has. Nothing else moves: no matching, no fragments, no handshake.
//
// Why: the every-step ghost update of the 2-core weak case (15 kB a rank) cost 8.4 µs a step
// through Open MPI's shared-memory transport, pieces included (4.5 µs to pack and post, 3.9 µs in
// the polls that copied it out), of a ~230 µs step; the same bytes through a channel took 1.7 µs
// in a loop of their own (docs/performance.md, session 23). The step's ranks meet anyway; the
// transport's own overhead was what the meeting cost beyond the waiting.
//
// Two slots suffice without waiting when every rank finishes one exchange before it starts the
// next (Halo's start/finish): a rank sends message k only after it has received message k - 1 of
// each rank it receives from, so a rank it sends to and receives from has read message k - 2, the
// one that used the slot. A sender still checks, and waits if need be (a rank that only sends to
// another is not held by it otherwise); the receiver's progress never waits on the sender's, so
// the wait ends.
//
// Memory order: the slot's number is an atomic word in the window, stored with release after the
// copy in and loaded with acquire before the copy out (the window's memory is ordinary shared
// memory; x86 and the C++ memory model order it like a thread's). Not for threads: one thread of a
// rank uses a rank's channels.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sable/parallel/comm.hpp"
#include "sable/parallel/shared_window.hpp"

namespace sable {

class NodeChannels {
 public:
  NodeChannels() = default;  // no channel: every message goes by MPI
  // Collective over `comm` (every rank calls it, with its own capacities). capacity[r]: the most
  // bytes this rank sends rank r in one message through the channel; 0: no channel. Ranks on
  // other nodes get no channel whatever is asked.
  // Freeing them is collective too (parallel/shared_window.hpp).
  NodeChannels(const Comm& comm, std::span<const std::size_t> capacity);
  NodeChannels(NodeChannels&&) noexcept = default;
  NodeChannels& operator=(NodeChannels&& o) noexcept;  // frees the old window before its group

  // Whether a message of `bytes` (> 0) to, or from, rank r goes through a channel: it does when it
  // fits the channel's capacity, which sender and receiver both know, so they answer alike.
  bool carries_to(int r, std::size_t bytes) const;
  // Whether a wait for a channel yields the core (NodeGroup::waits_yield).
  bool waits_yield() const { return group_.waits_yield(); }
  bool carries_from(int r, std::size_t bytes) const;
  // Whether every message of bytes[r] to rank r would go through a channel, or could not (rank r
  // on another node): if not, channels of more capacity are due. False before any channel is set
  // up (which ranks share the node is not known yet), unless nothing is to be sent.
  bool fit(std::span<const std::size_t> bytes) const;

  // Copies the segments, one after another, into the next slot to rank r and publishes them
  // (carries_to(r, their total) must hold).
  void send(int r, std::span<const std::span<const std::byte>> segments);
  // If the next message from rank r is in, copies it into the segments, one after another (their
  // total is its size), tells the sender and returns true; else false at once.
  bool try_receive(int r, std::span<const std::span<std::byte>> segments);

 private:
  struct Channel {
    std::byte* header = nullptr;  // the published and the read counters, a cache line each
    std::byte* slots = nullptr;   // two slots of `stride` bytes
    std::size_t capacity = 0;
    std::size_t stride = 0;
    std::uint64_t count = 0;      // messages sent (out) or received (in) so far
  };
  // Declared in this order: the window goes before the group it was allocated over.
  NodeGroup group_;
  SharedWindow window_;
  std::vector<Channel> out_, in_;  // per rank of comm
};

}  // namespace sable
