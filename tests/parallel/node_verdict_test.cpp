// The step's verdict through the node's shared memory (parallel/node_verdict.hpp) has the bits of
// MPI's reduction, round after round (both records of each rank used, each more than once), with
// and without held sums; a verdict carrying more sums than the records hold goes by MPI on every
// rank alike. Run by ctest under mpirun on 1–4 ranks (one node).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "sable/parallel/comm.hpp"
#include "sable/parallel/node_verdict.hpp"

namespace sable {
namespace {

std::vector<ExactSum3> held_sums(int rank, int round, std::size_t count) {
  std::vector<ExactSum3> sums(count);
  for (std::size_t k = 0; k < count; ++k)
    sums[k].add(Vec3{(rank % 2 == 0 ? 1.0 : -0.75) * (7.9 + 0.01 * static_cast<double>(k)), 1e-9 * round, -3.0 * rank});
  return sums;
}

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(NodeVerdict, EveryRoundHasTheBitsOfMpisReduction) {
  const Comm world = Comm::world();
  const int n = world.size(), me = world.rank();
  NodeVerdict verdict(world, 4);
  EXPECT_EQ(verdict.through_shared_memory(), n >= 2 && n <= NodeVerdict::kMostRanks);
  for (int round = 0; round < 7; ++round) {
    const unsigned bits = (round + me) % 3 == 0 ? 1u << ((round + me) % Comm::kVerdictBits) : 0u;
    const double value = 0.3 + 0.01 * ((round * 7 + me * 3) % 5);
    const std::size_t count = round % 2 == 0 ? 4 : 0;  // held sums on every other step, as the walls'
    std::vector<ExactSum3> a = held_sums(me, round, count), b = a;
    const Comm::BitsAndMax got = verdict.any_bits_and_max(bits, value, a);
    const Comm::BitsAndMax want = world.any_bits_and_max(bits, value, b);
    EXPECT_EQ(got.bits, want.bits) << "round " << round;
    EXPECT_TRUE(same(got.max, want.max)) << "round " << round;
    for (std::size_t k = 0; k < count; ++k) {
      EXPECT_TRUE(same(a[k].x.value(), b[k].x.value()) && same(a[k].y.value(), b[k].y.value()) &&
                  same(a[k].z.value(), b[k].z.value()))
          << "round " << round << ", sum " << k;
    }
  }
}

TEST(NodeVerdict, MoreSumsThanTheRecordsHoldGoByMpiOnEveryRank) {
  const Comm world = Comm::world();
  NodeVerdict verdict(world, 1);
  std::vector<ExactSum3> a = held_sums(world.rank(), 0, 3), b = a;
  const Comm::BitsAndMax got = verdict.any_bits_and_max(world.rank() == 0 ? 2u : 0u, 1.5, a);
  const Comm::BitsAndMax want = world.any_bits_and_max(world.rank() == 0 ? 2u : 0u, 1.5, b);
  EXPECT_EQ(got.bits, 2u);
  EXPECT_EQ(got.bits, want.bits);
  EXPECT_TRUE(same(got.max, want.max));
  for (std::size_t k = 0; k < 3; ++k) EXPECT_TRUE(same(a[k].x.value(), b[k].x.value()));
  // The next verdict through the records still meets every rank's same round.
  const Comm::BitsAndMax next = verdict.any_bits_and_max(world.rank() == world.size() - 1 ? 1u : 0u, 0.25);
  EXPECT_EQ(next.bits, 1u);
}

TEST(NodeVerdict, SwitchedOffItIsMpisReduction) {
  const Comm world = Comm::world();
  NodeVerdict verdict(world, 4, false);
  EXPECT_FALSE(verdict.through_shared_memory());
  const Comm::BitsAndMax got = verdict.any_bits_and_max(world.rank() == 0 ? 4u : 0u, 0.5 + world.rank());
  EXPECT_EQ(got.bits, 4u);
  EXPECT_EQ(got.max, 0.5 + (world.size() - 1));
}

}  // namespace
}  // namespace sable
