// A team of OpenMP threads kept across a stretch of the program, so that its threaded passes do
// not each open and close a parallel region. run(threads, program) opens one region: thread 0
// runs program() while the other threads wait for work; each fork(threads, pass) in it runs
// pass(t, threads) on every thread t (omp_get_thread_num() = t) and returns once all are done.
// Outside run(), fork opens a parallel region of its own, so that a pass is written once for both;
// a pass asked of another thread count than the team's runs as pass(0, 1).
// fork is called by the program's thread only (or by a pass, whose fork then runs alone).
//
// Why: a step had two regions, and libgomp's fork and join of one cost 0.6–1.4 µs empty on this
// host and 2–4 µs inside the step with the two cores far apart (a cache line's round trip
// 350–520 ns). A fork here is one cache line to each worker and one back: 0.12–0.6 µs empty, the
// step ~1 % faster on the weak 2-thread case (docs/performance.md, session 28).
//
// The program runs on the thread that called run(), the initial thread under MPI's funneled
// threading. Parallel regions the program opens itself run on that thread alone (OpenMP does not
// nest regions by default): their results are the same bits, only not threaded.
#pragma once

#include <omp.h>

#include <atomic>
#include <cstdint>
#include <exception>
#include <type_traits>
#include <vector>

namespace sable {

class ThreadTeam {
 public:
  // patience: pauses a waiting thread spins before it yields its core (waiting_patience).
  explicit ThreadTeam(int patience) : patience_(patience) {}
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  // Whether a run() is under way: fork() then hands its pass to the waiting threads.
  bool running() const { return size_ > 0; }

  template <class Program>
  void run(int threads, Program&& program);

  template <class Pass>
  void fork(int threads, Pass&& pass);

  // pass(t, nt) on the threads of a parallel region of its own (pass(0, 1) for threads ≤ 1).
  template <class Pass>
  static void in_region(int threads, Pass&& pass);

 private:
  // A waiting thread spins, then yields its core; a worker then sleeps until woken, since it may
  // wait through a long serial stretch of the program (a load-controlled lid's reduction over
  // ranks, a thread re-plan), on cores it may share.
  void pause(int& spins) const;
  void serve(int me, std::uint64_t start);
  std::exception_ptr join(std::uint64_t generation);
  void release(std::uint64_t generation);

  struct alignas(64) Worker {
    std::atomic<std::uint64_t> done{0};  // the generation of the last pass it finished
    std::exception_ptr error;            // what its pass threw
  };
  alignas(64) std::atomic<std::uint64_t> generation_{0};  // one more per pass; workers poll it
  // The pass to run, written before the generation that announces it (release).
  void (*pass_)(void*, int, int) = nullptr;
  void* pass_data_ = nullptr;
  bool stop_ = false;
  int size_ = 0;
  int patience_;
  std::vector<Worker> workers_;
};

template <class Program>
void ThreadTeam::run(int threads, Program&& program) {
  if (threads <= 1 || running() || omp_in_parallel()) {
    program();
    return;
  }
  if (workers_.size() != static_cast<std::size_t>(threads)) workers_ = std::vector<Worker>(static_cast<std::size_t>(threads));
  stop_ = false;
  // The generation the workers start from: the program may fork before a worker has looked.
  const std::uint64_t start = generation_.load(std::memory_order_relaxed);
  std::exception_ptr error;
#pragma omp parallel num_threads(threads)
  {
    const int me = omp_get_thread_num();
    if (me == 0) {
      const int size = omp_get_num_threads();
      size_ = size > 1 ? size : 0;  // the runtime may give fewer threads: passes then run alone
      try {
        program();
      } catch (...) {
        error = std::current_exception();
      }
      stop_ = true;
      if (size > 1) release(generation_.load(std::memory_order_relaxed) + 1);
      size_ = 0;
    } else {
      serve(me, start);
    }
  }
  if (error) std::rethrow_exception(error);
}

template <class Pass>
void ThreadTeam::in_region(int threads, Pass&& pass) {
  if (threads <= 1) {
    pass(0, 1);
    return;
  }
  std::exception_ptr error;
#pragma omp parallel num_threads(threads)
  {
    try {
      pass(omp_get_thread_num(), omp_get_num_threads());
    } catch (...) {
#pragma omp critical(sable_thread_team_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

template <class Pass>
void ThreadTeam::fork(int threads, Pass&& pass) {
  if (!running()) {
    in_region(threads, pass);
    return;
  }
  if (threads != size_ || omp_get_thread_num() != 0) {  // or a pass that forks: it runs alone
    pass(0, 1);
    return;
  }
  using P = std::remove_reference_t<Pass>;
  pass_data_ = const_cast<void*>(static_cast<const void*>(&pass));
  pass_ = [](void* data, int t, int nt) { (*static_cast<P*>(data))(t, nt); };
  const std::uint64_t g = generation_.load(std::memory_order_relaxed) + 1;
  release(g);
  std::exception_ptr error;
  try {
    pass(0, size_);
  } catch (...) {
    error = std::current_exception();
  }
  std::exception_ptr theirs = join(g);
  if (error) std::rethrow_exception(error);
  if (theirs) std::rethrow_exception(theirs);
}

// Whether OpenMP was asked to let waiting threads sleep (OMP_WAIT_POLICY=passive).
bool waits_passively();

// pass(t, nt) on `threads` threads: the team's when it is running, else a parallel region's.
template <class Pass>
void fork(ThreadTeam* team, int threads, Pass&& pass) {
  if (team != nullptr) {
    team->fork(threads, pass);
  } else {
    ThreadTeam::in_region(threads, pass);
  }
}

}  // namespace sable
