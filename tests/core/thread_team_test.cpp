// The team of threads that the plain steps run their passes on (core/thread_team.hpp): each pass
// runs once on every thread with its number, its writes are seen by the program after the fork,
// errors reach the program, and a worker that slept through a long serial stretch still serves.
#include "sable/core/thread_team.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <array>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sable {
namespace {

constexpr int kPatience = 64;

TEST(ThreadTeam, AForkRunsThePassOnceOnEveryThreadWithItsOpenMPNumber) {
  ThreadTeam team(kPatience);
  std::array<int, 2> runs{}, numbers{-1, -1}, sizes{};
  team.run(2, [&] {
    EXPECT_TRUE(team.running());
    team.fork(2, [&](int t, int nt) {
      ++runs[static_cast<std::size_t>(t)];
      numbers[static_cast<std::size_t>(t)] = omp_get_thread_num();
      sizes[static_cast<std::size_t>(t)] = nt;
    });
  });
  EXPECT_FALSE(team.running());
  EXPECT_EQ(runs, (std::array<int, 2>{1, 1}));
  EXPECT_EQ(numbers, (std::array<int, 2>{0, 1}));
  EXPECT_EQ(sizes, (std::array<int, 2>{2, 2}));
}

TEST(ThreadTeam, EachPassSeesTheLastPassesWritesOfEveryThread) {
  ThreadTeam team(kPatience);
  constexpr long kForks = 20000;
  // Pass f writes row f % 2 and reads the other row, which pass f − 1 wrote (on the other thread).
  std::array<std::array<long, 2>, 2> row{};
  long stale = 0, seen_by_program = 0;
  team.run(2, [&] {
    for (long f = 0; f < kForks; ++f) {
      const auto now = static_cast<std::size_t>(f % 2), last = 1 - now;
      team.fork(2, [&](int t, int) {
        const auto me = static_cast<std::size_t>(t);
        row[now][me] = row[last][1 - me] == f ? f + 1 : -1;  // -1: it saw a stale value
      });
      if (row[now][0] == f + 1 && row[now][1] == f + 1) {
        ++seen_by_program;
      } else {
        ++stale;
        row[now] = {f + 1, f + 1};
      }
    }
  });
  EXPECT_EQ(stale, 0);
  EXPECT_EQ(seen_by_program, kForks);
}

TEST(ThreadTeam, AWorkersErrorReachesTheProgramAndTheTeamServesOn) {
  ThreadTeam team(kPatience);
  int after = 0;
  EXPECT_THROW(team.run(2,
                        [&] {
                          try {
                            team.fork(2, [](int t, int) {
                              if (t == 1) throw std::runtime_error("a worker's pass failed");
                            });
                          } catch (const std::runtime_error&) {
                            team.fork(2, [&](int t, int) {
                              if (t == 1) ++after;
                            });
                            throw;
                          }
                        }),
               std::runtime_error);
  EXPECT_EQ(after, 1);
  // The team is whole again for the next run.
  int both = 0;
  team.run(2, [&] { team.fork(2, [&](int t, int) { (void)t; }); both = 1; });
  EXPECT_EQ(both, 1);
}

TEST(ThreadTeam, AWorkerAsleepThroughALongSerialStretchStillServes) {
  ThreadTeam team(kPatience);
  std::array<int, 2> runs{};
  team.run(2, [&] {
    team.fork(2, [&](int t, int) { ++runs[static_cast<std::size_t>(t)]; });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // past the spins and yields
    team.fork(2, [&](int t, int) { ++runs[static_cast<std::size_t>(t)]; });
  });
  EXPECT_EQ(runs, (std::array<int, 2>{2, 2}));
}

TEST(ThreadTeam, OutsideARunAForkOpensARegionOfItsOwn) {
  ThreadTeam team(kPatience);
  std::array<int, 2> runs{};
  int in_parallel = 0;
  team.fork(2, [&](int t, int nt) {
    ASSERT_EQ(nt, omp_get_num_threads());
    ++runs[static_cast<std::size_t>(t)];
    if (t == 0) in_parallel = omp_in_parallel() ? 1 : 0;
  });
  // OpenMP may give fewer threads than asked for; every thread it gives runs once.
  EXPECT_EQ(runs[0], 1);
  EXPECT_LE(runs[1], 1);
  EXPECT_EQ(in_parallel, runs[1]);
}

TEST(ThreadTeam, APassForAnotherThreadCountRunsAloneOnTheProgramsThread) {
  ThreadTeam team(kPatience);
  std::vector<std::array<int, 2>> seen;
  team.run(2, [&] {
    team.fork(3, [&](int t, int nt) { seen.push_back({t, nt}); });
    team.fork(1, [&](int t, int nt) { seen.push_back({t, nt}); });
  });
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0], (std::array<int, 2>{0, 1}));
  EXPECT_EQ(seen[1], (std::array<int, 2>{0, 1}));
}

TEST(ThreadTeam, ARunInsideARunIsTheProgramItself) {
  ThreadTeam team(kPatience);
  int inner = 0;
  team.run(2, [&] {
    team.run(2, [&] { ++inner; });
    team.fork(2, [&](int t, int) {
      if (t == 1) ++inner;
    });
  });
  EXPECT_EQ(inner, 2);
}

}  // namespace
}  // namespace sable
