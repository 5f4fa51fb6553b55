// How long a cache line takes to travel between two cores and back: two threads, each pinned to
// its core, pass a counter through one atomic word (each waits for the other's increment). Threads
// that share the particle fields pay this for every line the other core wrote last (a grain on the
// boundary between their shares, a barrier); ranks pay it once per packed message.
// docs/performance.md, "Strong and weak scaling".
//
//   sable_bench_core_latency [core_a core_b [round_trips]]     (defaults: 0 1 200000)
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

bool pin_to(int core) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

long argument(int argc, char** argv, int k, long fallback, long lo, long hi) {
  if (argc <= k) return fallback;
  char* end = nullptr;
  const long v = std::strtol(argv[k], &end, 10);
  if (end == argv[k] || *end != '\0' || v < lo || v > hi) {
    std::fprintf(stderr, "sable_bench_core_latency: argument %d '%s' must be an integer in [%ld, %ld]\n", k, argv[k], lo,
                 hi);
    std::exit(2);
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  const long cores = static_cast<long>(std::thread::hardware_concurrency());
  const int a = static_cast<int>(argument(argc, argv, 1, 0, 0, cores - 1));
  const int b = static_cast<int>(argument(argc, argv, 2, 1, 0, cores - 1));
  const long trips = argument(argc, argv, 3, 200000, 1, 1L << 30);
  if (a == b) {  // two spinning threads on one core would take turns at the scheduler's pace
    std::fprintf(stderr, "sable_bench_core_latency: core_a and core_b must differ (both are %d)\n", a);
    return 2;
  }
  alignas(64) std::atomic<long> word{0};
  bool pinned_b = false;
  std::thread partner([&] {
    pinned_b = pin_to(b);
    for (long i = 0; i < trips; ++i) {
      while (word.load(std::memory_order_acquire) != 2 * i + 1) {
      }
      word.store(2 * i + 2, std::memory_order_release);
    }
  });
  if (!pin_to(a)) {
    std::fprintf(stderr, "sable_bench_core_latency: cannot pin to core %d\n", a);
    partner.join();
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < trips; ++i) {
    word.store(2 * i + 1, std::memory_order_release);
    while (word.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  partner.join();
  if (!pinned_b) {
    std::fprintf(stderr, "sable_bench_core_latency: cannot pin to core %d\n", b);
    return 1;
  }
  const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(trips);
  std::printf("cores %d <-> %d: %.1f ns a round trip of one cache line (%ld round trips)\n", a, b, ns, trips);
  return 0;
}
