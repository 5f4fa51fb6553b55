// What a meeting of the threads costs, and what the plain steps' team of threads (core/thread_team.hpp)
// buys on a scene, both measured as ratios inside one process so that a noisy host's slow
// stretches fall on both sides alike:
//   1. an empty OpenMP parallel region against an empty pass of a running ThreadTeam, per call,
//      in alternating blocks of calls;
//   2. the scene stepped by two simulations of it, one with the team and one without
//      (parallel.thread_team), in alternating chunks of steps: each one's time a step, their
//      paired ratio, and a check that both ended with the same bits.
// docs/performance.md, session 28. Run with the threads bound (OMP_NUM_THREADS=2
// OMP_PROC_BIND=close OMP_PLACES=cores OMP_WAIT_POLICY=active):
//   sable_bench_thread_team SCENE [chunks [steps_per_chunk]]       (defaults: 20 200)
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "sable/core/thread_team.hpp"
#include "sable/neighbor/colored_traversal.hpp"
#include "sable/parallel/comm.hpp"
#include "sable/scene/scene.hpp"
#include "sable/sim/simulation.hpp"

namespace {

using Clock = std::chrono::steady_clock;

long argument(int argc, char** argv, int k, long fallback, long lo, long hi) {
  if (argc <= k) return fallback;
  char* end = nullptr;
  const long v = std::strtol(argv[k], &end, 10);
  if (end == argv[k] || *end != '\0' || v < lo || v > hi) {
    std::fprintf(stderr, "sable_bench_thread_team: argument %d '%s' must be an integer in [%ld, %ld]\n", k, argv[k], lo, hi);
    std::exit(2);
  }
  return v;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

template <class F>
double seconds(F&& f) {
  const auto start = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Part 1: µs per call of each way of meeting, median over alternating blocks.
void meetings(int threads) {
  constexpr int kBlocks = 40, kCalls = 2000;
  std::vector<double> region, team_pass;
  volatile int sink = 0;
  sable::ThreadTeam team(sable::waiting_patience(threads));
  for (int b = 0; b < kBlocks; ++b) {
    region.push_back(seconds([&] {
                       for (int c = 0; c < kCalls; ++c) {
#pragma omp parallel num_threads(threads)
                         if (omp_get_thread_num() < 0) sink = 1;
                       }
                     }) /
                     kCalls);
    team.run(threads, [&] {
      team_pass.push_back(seconds([&] {
                            for (int c = 0; c < kCalls; ++c)
                              team.fork(threads, [&](int t, int) {
                                if (t < 0) sink = 1;
                              });
                          }) /
                          kCalls);
    });
  }
  const double r = median(region), p = median(team_pass);
  std::printf("meeting of %d threads, median of %d blocks of %d calls:\n", threads, kBlocks, kCalls);
  std::printf("  empty OpenMP parallel region  %7.2f us a call\n", 1e6 * r);
  std::printf("  empty pass of a ThreadTeam    %7.2f us a call  (%.2f of the region)\n", 1e6 * p, p / r);
}

}  // namespace

int main(int argc, char** argv) {
  sable::MpiSession mpi(&argc, &argv);
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr, "usage: sable_bench_thread_team SCENE [chunks [steps_per_chunk]]   (defaults: 20 200)\n");
    return 2;
  }
  const long chunks = argument(argc, argv, 2, 20, 1, 100000);
  const long steps = argument(argc, argv, 3, 200, 1, 100000000);
  const int threads = omp_get_max_threads();
  if (threads < 2) {
    std::fprintf(stderr, "sable_bench_thread_team: OMP_NUM_THREADS is %d; the team needs at least 2 threads\n", threads);
    return 2;
  }
  try {
    meetings(threads);
    sable::Scene with = sable::load_scene(argv[1]);
    sable::Scene without = sable::load_scene(argv[1]);
    with.parallel.thread_team = true;
    without.parallel.thread_team = false;
    sable::Simulation a(std::move(with.system), with.skin, sable::Distribution::replicated, with.parallel);
    sable::Simulation b(std::move(without.system), without.skin, sable::Distribution::replicated, without.parallel);
    a.setup();
    b.setup();
    std::vector<double> ta, tb, ratio;
    for (long c = 0; c < chunks; ++c) {
      // Which goes first alternates: a slow stretch of the host is as likely to hit either.
      double sa = 0.0, sb = 0.0;
      if (c % 2 == 0) {
        sa = seconds([&] { a.advance(steps); });
        sb = seconds([&] { b.advance(steps); });
      } else {
        sb = seconds([&] { b.advance(steps); });
        sa = seconds([&] { a.advance(steps); });
      }
      ta.push_back(sa / static_cast<double>(steps));
      tb.push_back(sb / static_cast<double>(steps));
      ratio.push_back(sa / sb);
    }
    const auto& pa = a.system().particles;
    const auto& pb = b.system().particles;
    bool same = pa.size() == pb.size();
    for (std::size_t i = 0; same && i < pa.size(); ++i)
      same = std::memcmp(&pa.position[i], &pb.position[i], sizeof pa.position[i]) == 0 &&
             std::memcmp(&pa.velocity[i], &pb.velocity[i], sizeof pa.velocity[i]) == 0;
    std::printf("%s, %zu grains, %d threads, %ld chunks of %ld steps, alternating:\n", argv[1], pa.owned(), threads,
                chunks, steps);
    std::printf("  with the team     %8.1f us a step (median chunk)\n", 1e6 * median(ta));
    std::printf("  a region a pass   %8.1f us a step (median chunk)\n", 1e6 * median(tb));
    std::printf("  team / regions    %8.3f median of the chunks' ratios [%.3f, %.3f]\n", median(ratio),
                *std::min_element(ratio.begin(), ratio.end()), *std::max_element(ratio.begin(), ratio.end()));
    std::printf("  same bits at the end: %s\n", same ? "yes" : "NO");
    return same ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sable_bench_thread_team: %s\n", e.what());
    return 1;
  }
}
