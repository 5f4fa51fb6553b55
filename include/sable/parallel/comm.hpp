// The ranks of a run and the few collective operations the engine needs. A cheap handle on an MPI
// communicator: copying it does not duplicate the communicator. Every reduction that feeds back
// into the dynamics is exact (integers, or ExactSum's fixed point), so results do not depend on
// the number or order of ranks. This header does not include <mpi.h>, so that what holds a Comm
// (a System, a Scene) does not pull MPI into every reader; code that calls MPI itself gets the
// communicator from parallel/mpi_comm.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "sable/core/exact_sum.hpp"

namespace sable {

class NodeChannels;
struct CommHandle;   // the MPI communicator (parallel/mpi_comm.hpp)
struct MpiRequests;  // an exchange's MPI requests (parallel/comm.cpp)

// A point-to-point exchange in flight (Comm::start_exchange). Its messages read and fill the
// caller's buffers, which must outlive it; it waits for them when it ends, so that MPI never
// writes into a freed buffer. MPI moves a message only inside its calls (Open MPI's shared-memory
// transport sends one above 4 kB by rendezvous, a handshake each side must answer): arrived()
// lets it progress while the caller computes. Messages through node channels (from: the rank they
// come from; into: the receiver's segments) are copied out by the first arrived() that finds them.
class PendingExchange {
 public:
  struct FromChannel {
    int from = 0;
    std::span<const std::span<std::byte>> into;
  };
  PendingExchange();
  PendingExchange(std::unique_ptr<MpiRequests> requests, NodeChannels* channels, std::vector<FromChannel> shared);
  PendingExchange(PendingExchange&& o) noexcept;
  PendingExchange& operator=(PendingExchange&& o) noexcept;
  PendingExchange(const PendingExchange&) = delete;
  PendingExchange& operator=(const PendingExchange&) = delete;
  ~PendingExchange();

  // Progresses the messages; true once every message to this rank is in (and stays true).
  bool arrived();
  void wait_arrived();
  // Every message in and every message out: the send buffers may be written again.
  void wait();

 private:
  bool shared_arrived();

  std::unique_ptr<MpiRequests> mpi_;  // null: no MPI message
  NodeChannels* channels_ = nullptr;
  std::vector<FromChannel> shared_;
};

class Comm {
 public:
  // All processes of the run (the default) or this process alone.
  static Comm world();
  static Comm self();

  int rank() const;
  int size() const;
  bool root() const { return rank() == 0; }
  // How many ranks of this communicator share this rank's node (shared memory). Collective.
  int ranks_on_node() const;
  const CommHandle& handle() const { return *handle_; }

  bool any(bool local) const;
  // The or of flags (below 2^kVerdictBits) and the largest of values ≥ 0, in one reduction: the
  // questions every rank must answer alike at each step, and the fastest grain's speed, which
  // keeps the ranks' near lists (neighbor/near_list.hpp) on one schedule. `sums` are summed over
  // the ranks in the same reduction, exactly as sum() does (the previous step's wall resultants
  // of a scene that needs them only later: one meeting of the ranks a step fewer).
  static constexpr int kVerdictBits = 8;
  struct BitsAndMax {
    unsigned bits = 0;
    double max = 0.0;
  };
  BitsAndMax any_bits_and_max(unsigned bits, double value, std::span<ExactSum3> sums = {}) const;
  double max(double local) const;
  std::int64_t sum(std::int64_t local) const;
  std::int64_t max(std::int64_t local) const;
  // Element-wise sums and maxima of integer vectors (all ranks pass the same length).
  void sum(std::span<std::int64_t> values) const;
  void max(std::span<std::int64_t> values) const;
  // Element-wise over ranks for reports (timings): a sum of doubles rounds as the reduction tree
  // goes, so nothing that feeds back into the dynamics uses these.
  void sum(std::span<double> values) const;
  void min(std::span<double> values) const;
  void max(std::span<double> values) const;
  // Every rank's value, in rank order, on every rank.
  std::vector<double> all_gather(double local) const;
  // Exact sums over ranks: every rank ends with the same bits (one MPI_Allreduce whose operation
  // adds the fixed-point integers: the volume does not grow with the number of ranks).
  void sum(std::span<ExactSum> values) const;
  void sum(std::span<ExactSum3> values) const;

  // Sends send[r] to rank r (empty buffers included) and returns what each rank sent here.
  std::vector<std::vector<std::byte>> exchange(const std::vector<std::vector<std::byte>>& send) const;
  // The same when the receiver knows how many bytes each rank sends (no count exchange): recv[r]
  // arrives sized to what rank r sends, and its storage is reused (the every-step ghost update).
  void exchange(const std::vector<std::vector<std::byte>>& send, std::vector<std::vector<std::byte>>& recv) const;
  // Messages up to kEagerPiecesUpTo bytes travel in pieces of kEagerPieceBytes. Open MPI's
  // shared-memory transport sends a message above its eager limit (4 kB with the header) by
  // rendezvous: the receiver copies it out of the sender's memory with a system call
  // (process_vm_readv) inside one of its MPI calls, and the sender waits for its answer. For the
  // ~20 kB ghost update of the 2-core weak case that copy took 3–4 µs a poll, paid in full by the
  // rank that polls (docs/performance.md, session 20). Eager pieces are copied into shared memory
  // as they are sent and out of it as they are received; MPICH's eager limit is higher, and a
  // network's messages of this size are eager too. Larger messages (a cluster's ghost layers) go
  // whole: there the bandwidth counts, which the rendezvous gets.
  static constexpr std::size_t kEagerPieceBytes = 4000;
  static constexpr std::size_t kEagerPiecesUpTo = 16 * kEagerPieceBytes;
  // That exchange started, not waited for: the caller computes while the messages travel.
  [[nodiscard]] PendingExchange start_exchange(const std::vector<std::vector<std::byte>>& send,
                                               std::vector<std::vector<std::byte>>& recv) const;
  // The same with each message as consecutive segments, so that a receiver can take each segment
  // straight where it belongs (the ghost update: one field after another, into the ghosts' slots).
  // The pieces follow the segments (a piece never spans two); sender and receiver must give the
  // same segment sizes. A message above kEagerPiecesUpTo goes as one message a segment.
  // With `channels`, a message that one of them carries (NodeChannels::carries_to/from: the
  // sender's and the receiver's view agree) goes through shared memory instead, whole; the
  // channels must outlive the exchange.
  using Segments = std::vector<std::span<std::byte>>;
  using ConstSegments = std::vector<std::span<const std::byte>>;
  [[nodiscard]] PendingExchange start_exchange(const std::vector<ConstSegments>& send, std::vector<Segments>& recv,
                                               NodeChannels* channels = nullptr) const;
  void broadcast(std::vector<int>& values, int root) const;
  void broadcast(std::string& text, int root) const;
  void barrier() const;

 private:
  explicit Comm(const CommHandle* h) : handle_(h) {}
  const CommHandle* handle_;  // one of the two static handles of comm.cpp
};

// The verdict's record (Comm::any_bits_and_max) as words, for a transport of its own
// (parallel/node_verdict.hpp): each rank writes its own, merges the others' into it (flags and the
// value by their maximum, sums exactly: associative and commutative, so any order gives the same
// bits) and reads the result.
struct VerdictRecord {
  static std::size_t words(std::size_t sums);
  // Throws std::logic_error for flags beyond Comm::kVerdictBits.
  static void write(unsigned bits, double value, std::span<const ExactSum3> sums, std::uint64_t* words);
  static void merge(const std::uint64_t* in, std::uint64_t* inout, std::size_t sums);
  // The flags and the value; `sums` get the summed ones.
  static Comm::BitsAndMax read(const std::uint64_t* words, std::span<ExactSum3> sums);
};

// MPI_Init/MPI_Finalize for a program's lifetime (threads: funneled, OpenMP regions do not call MPI).
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

}  // namespace sable
