#include "sable/core/thread_team.hpp"

#include <strings.h>

#include <cstdlib>

#include "sable/core/spin_wait.hpp"

namespace sable {

namespace {
// Yields before a waiting worker sleeps: ~1 ms of a core's turns when the team has its cores to
// itself (a yield then returns at once), long enough for any pass or verdict of a step.
constexpr int kYieldsBeforeSleep = 1 << 12;
}  // namespace

bool waits_passively() {
  const char* policy = std::getenv("OMP_WAIT_POLICY");
  return policy != nullptr && strcasecmp(policy, "passive") == 0;
}

void ThreadTeam::pause(int& spins) const { spin_or_yield(spins, patience_); }

void ThreadTeam::release(std::uint64_t generation) {
  generation_.store(generation, std::memory_order_release);
  generation_.notify_all();  // a worker asleep in serve(); a check of a counter when none is
}

void ThreadTeam::serve(int me, std::uint64_t start) {
  Worker& w = workers_[static_cast<std::size_t>(me)];
  std::uint64_t seen = start;
  for (;;) {
    int spins = 0;
    std::uint64_t g = generation_.load(std::memory_order_acquire);
    while (g == seen) {
      if (spins < patience_ + kYieldsBeforeSleep) {
        pause(spins);
      } else {
        generation_.wait(seen, std::memory_order_acquire);
      }
      g = generation_.load(std::memory_order_acquire);
    }
    seen = g;
    if (stop_) return;
    try {
      pass_(pass_data_, me, size_);
    } catch (...) {
      w.error = std::current_exception();
    }
    w.done.store(g, std::memory_order_release);
  }
}

std::exception_ptr ThreadTeam::join(std::uint64_t generation) {
  std::exception_ptr first;
  for (std::size_t t = 1; t < static_cast<std::size_t>(size_); ++t) {
    Worker& w = workers_[t];
    for (int spins = 0; w.done.load(std::memory_order_acquire) != generation;) pause(spins);
    if (w.error && !first) first = w.error;
    w.error = nullptr;
  }
  return first;
}

}  // namespace sable
