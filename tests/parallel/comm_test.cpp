// Exact sums over the ranks: the reduction adds every rank's fixed-point integers, carrying from
// the low 64 bits into the high ones, and gives the bits a single process gets by adding the
// same terms in any order; a non-finite term on any rank marks the sum non-finite everywhere.
// The step's verdict (flags or-ed, the largest speed) is the same on every rank whichever rank
// raised a flag or holds the largest value. Run by ctest under mpirun on 1–4 ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include "sable/parallel/comm.hpp"

namespace sable {
namespace {

// Terms whose fixed-point integers fill the low word: 7.9 · 2^60 is above 2^62, so two of them
// carry into the high word; the signs alternate so that borrows happen too.
double term(int rank, int k) { return (rank % 2 == 0 ? 1.0 : -0.75) * (7.9 + 0.013 * k + 1e-9 * rank); }

TEST(CommExactSum, TheSumOverRanksHasTheBitsOfOneProcessAddingEveryTerm) {
  const Comm world = Comm::world();
  const int n = world.size();
  constexpr int kValues = 5;
  std::vector<ExactSum> mine(kValues);
  for (int k = 0; k < kValues; ++k)
    for (int t = 0; t < 3; ++t) mine[static_cast<std::size_t>(k)].add(term(world.rank(), k) * (1 + t));
  world.sum(std::span<ExactSum>(mine));
  for (int k = 0; k < kValues; ++k) {
    ExactSum serial;  // the same terms, added by one process, last rank first
    for (int r = n - 1; r >= 0; --r)
      for (int t = 0; t < 3; ++t) serial.add(term(r, k) * (1 + t));
    const double a = mine[static_cast<std::size_t>(k)].value(), b = serial.value();
    EXPECT_EQ(std::memcmp(&a, &b, sizeof(double)), 0) << a << " against " << b;
  }
}

TEST(CommExactSum, ANonFiniteTermOnOneRankMakesTheSumNonFiniteOnEvery) {
  const Comm world = Comm::world();
  std::vector<ExactSum> mine(2);
  mine[0].add(1.0);
  mine[1].add(world.rank() == world.size() - 1 ? std::numeric_limits<double>::quiet_NaN() : 2.0);
  world.sum(std::span<ExactSum>(mine));
  EXPECT_DOUBLE_EQ(mine[0].value(), static_cast<double>(world.size()));
  EXPECT_FALSE(std::isfinite(mine[1].value()));
}

TEST(CommVerdict, EveryRankGetsTheOrOfAllFlagsAndTheLargestValue) {
  const Comm world = Comm::world();
  const int r = world.rank(), n = world.size();
  // Rank r raises flag r mod 8 and flag 7 on the last rank only; the values rise, then fall, with
  // the largest (as bits: an exact copy) on the middle rank.
  const unsigned mine = (1u << (r % Comm::kVerdictBits)) | (r == n - 1 ? 1u << 7 : 0u);
  const double largest = 0.1234567890123456789;
  const double value = r == n / 2 ? largest : largest * (0.5 + 0.01 * r);
  const Comm::BitsAndMax v = world.any_bits_and_max(mine, value);
  unsigned expected = 1u << 7;
  for (int q = 0; q < n; ++q) expected |= 1u << (q % Comm::kVerdictBits);
  EXPECT_EQ(v.bits, expected);
  EXPECT_EQ(std::memcmp(&v.max, &largest, sizeof(double)), 0) << v.max;
}

TEST(CommVerdict, ZeroSpeedsGiveZeroAndANaNOnOneRankReachesEvery) {
  const Comm world = Comm::world();
  // −0 (a grain at rest whose product came out signed) counts as 0.
  EXPECT_EQ(world.any_bits_and_max(0u, world.rank() == 0 ? -0.0 : 0.0).max, 0.0);
  const double nan = -std::numeric_limits<double>::quiet_NaN();  // x86's default NaN is negative
  const Comm::BitsAndMax v = world.any_bits_and_max(0u, world.rank() == world.size() - 1 ? nan : 3.0);
  EXPECT_TRUE(std::isnan(v.max));
  EXPECT_EQ(v.bits, 0u);
}

TEST(CommVerdict, FlagsBeyondTheVerdictsBitsAreRefused) {
  EXPECT_THROW(Comm::world().any_bits_and_max(1u << Comm::kVerdictBits, 0.0), std::logic_error);
}

}  // namespace
}  // namespace sable
