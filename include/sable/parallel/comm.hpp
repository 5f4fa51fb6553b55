// The ranks of a run and the few collective operations the engine needs. A cheap handle on an MPI
// communicator: copying it does not duplicate the communicator. Every reduction that feeds back
// into the dynamics is exact (integers, or ExactSum's fixed point), so results do not depend on
// the number or order of ranks.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sable/core/exact_sum.hpp"

namespace sable {

class Comm {
 public:
  // All processes of the run (the default) or this process alone.
  static Comm world() { return Comm(MPI_COMM_WORLD); }
  static Comm self() { return Comm(MPI_COMM_SELF); }

  int rank() const;
  int size() const;
  bool root() const { return rank() == 0; }
  MPI_Comm raw() const { return comm_; }

  bool any(bool local) const;
  // The or of flags (below 2^kVerdictBits) and the largest of values ≥ 0, in one reduction: the
  // questions every rank must answer alike at each step, and the fastest grain's speed, which
  // keeps the ranks' near lists (neighbor/near_list.hpp) on one schedule.
  static constexpr int kVerdictBits = 8;
  struct BitsAndMax {
    unsigned bits = 0;
    double max = 0.0;
  };
  BitsAndMax any_bits_and_max(unsigned bits, double value) const;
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
  // Exact sums over ranks: every rank ends with the same bits (one MPI_Allreduce whose operation
  // adds the fixed-point integers: the volume does not grow with the number of ranks).
  void sum(std::span<ExactSum> values) const;
  void sum(std::span<ExactSum3> values) const;

  // Sends send[r] to rank r (empty buffers included) and returns what each rank sent here.
  std::vector<std::vector<std::byte>> exchange(const std::vector<std::vector<std::byte>>& send) const;
  // The same when the receiver knows how many bytes each rank sends (no count exchange): recv[r]
  // arrives sized to what rank r sends, and its storage is reused (the every-step ghost update).
  void exchange(const std::vector<std::vector<std::byte>>& send, std::vector<std::vector<std::byte>>& recv) const;
  void broadcast(std::vector<int>& values, int root) const;
  void broadcast(std::string& text, int root) const;
  void barrier() const;

 private:
  explicit Comm(MPI_Comm c) : comm_(c) {}
  MPI_Comm comm_;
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
