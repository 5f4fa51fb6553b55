// Exact sums over the ranks: the reduction adds every rank's fixed-point integers, carrying from
// the low 64 bits into the high ones, and gives the bits a single process gets by adding the
// same terms in any order; a non-finite term on any rank marks the sum non-finite everywhere.
// The step's verdict (flags or-ed, the largest speed) is the same on every rank whichever rank
// raised a flag or holds the largest value. Run by ctest under mpirun on 1–4 ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <cstddef>
#include <limits>
#include <utility>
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

TEST(CommVerdict, SumsInTheVerdictGetTheBitsOfTheirOwnExactSum) {
  const Comm world = Comm::world();
  const int r = world.rank();
  // Terms whose rounded double sum depends on the order, a non-finite one on the last rank.
  auto terms = [&] {
    std::vector<ExactSum3> t(4);
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double s = (r % 2 == 0 ? 1.0 : -1.0) * (1.0 + 1e-3 * static_cast<double>(k));
      t[k].add(Vec3{s * 1e8, 1e-9 * (r + 1), 0.1 * (r + 1) * static_cast<double>(k)});
      t[k].add(Vec3{0.3, -1e8 * s, 1.0 / 3.0});
    }
    if (r == world.size() - 1) t[3].add(Vec3{std::numeric_limits<double>::infinity(), 0.0, 0.0});
    return t;
  };
  std::vector<ExactSum3> alone = terms(), with_verdict = terms();
  world.sum(std::span<ExactSum3>(alone));
  const Comm::BitsAndMax v = world.any_bits_and_max(r == 0 ? 4u : 0u, 0.5 + r, with_verdict);
  EXPECT_EQ(v.bits, 4u);
  EXPECT_EQ(v.max, 0.5 + (world.size() - 1));
  for (std::size_t k = 0; k < alone.size(); ++k) {
    const Vec3 a = alone[k].value(), b = with_verdict[k].value();
    EXPECT_EQ(std::memcmp(&a, &b, sizeof(Vec3)), 0) << "sum " << k;
  }
  EXPECT_FALSE(std::isfinite(with_verdict[3].value().x));
  EXPECT_DOUBLE_EQ(with_verdict[0].value().z, world.size() / 3.0);
}

TEST(CommVerdict, FlagsBeyondTheVerdictsBitsAreRefused) {
  EXPECT_THROW(Comm::world().any_bits_and_max(1u << Comm::kVerdictBits, 0.0), std::logic_error);
}

TEST(CommAllGather, EveryRankGetsEveryRanksValueInRankOrder) {
  const Comm world = Comm::world();
  const std::vector<double> all = world.all_gather(0.5 + world.rank());
  ASSERT_EQ(all.size(), static_cast<std::size_t>(world.size()));
  for (int r = 0; r < world.size(); ++r) EXPECT_EQ(all[static_cast<std::size_t>(r)], 0.5 + r);
}

// Rank s sends rank r a message of 5000 + 97 (s + 2 r) bytes (above Open MPI's 4 kB eager limit
// for most pairs: the rendezvous, which needs both sides' progress), or none when s + r is 3.
std::vector<std::byte> message(int from, int to) {
  if (from != to && from + to == 3) return {};
  std::vector<std::byte> m(static_cast<std::size_t>(5000 + 97 * (from + 2 * to)));
  for (std::size_t k = 0; k < m.size(); ++k) m[k] = static_cast<std::byte>((k * 31 + 7 * static_cast<std::size_t>(from) + static_cast<std::size_t>(to)) & 0xff);
  return m;
}

TEST(CommExchangeInFlight, DeliversWhatTheBlockingExchangeDoesWhileTheRankComputes) {
  const Comm world = Comm::world();
  const int n = world.size(), me = world.rank();
  std::vector<std::vector<std::byte>> send(static_cast<std::size_t>(n)), recv(static_cast<std::size_t>(n)),
      blocking(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    send[static_cast<std::size_t>(r)] = message(me, r);
    recv[static_cast<std::size_t>(r)].resize(message(r, me).size());
    blocking[static_cast<std::size_t>(r)].resize(message(r, me).size());
  }
  world.exchange(send, blocking);
  {
    PendingExchange pending = world.start_exchange(send, recv);
    // Computing between the polls, as the force loop does between blocks.
    double x = 1.0;
    int polls = 0;
    while (!pending.arrived()) {
      for (int k = 0; k < 1000; ++k) x = x * 1.0000001 + 1e-9;
      ASSERT_LT(++polls, 100'000'000) << "the messages never arrived";
    }
    EXPECT_TRUE(pending.arrived()) << "arrived stays true";
    EXPECT_GT(x, 0.0);
  }  // the sends end with it
  for (int r = 0; r < n; ++r) {
    EXPECT_EQ(recv[static_cast<std::size_t>(r)], message(r, me)) << "from rank " << r;
    EXPECT_EQ(blocking[static_cast<std::size_t>(r)], message(r, me)) << "from rank " << r;
  }
}

TEST(CommExchangeInFlight, SegmentsArriveWhereTheReceiverPutsThem) {
  // Each message as segments of 0, 4500 (two eager pieces), 7 + to and 3 + from bytes, received
  // into separate buffers; and one of 70 000 bytes in two segments (above the eager pieces: each
  // segment whole). The bytes must land segment by segment as the sender laid them out.
  const Comm world = Comm::world();
  const int n = world.size(), me = world.rank();
  for (const bool large : {false, true}) {
    auto sizes = [large](int from, int to) {
      return large ? std::vector<std::size_t>{30'000, 40'000}
                   : std::vector<std::size_t>{0, 4500, 7 + static_cast<std::size_t>(to), 3 + static_cast<std::size_t>(from)};
    };
    auto bytes = [&](int from, int to) {
      std::size_t b = 0;
      for (const std::size_t s : sizes(from, to)) b += s;
      std::vector<std::byte> m(b);
      for (std::size_t k = 0; k < b; ++k)
        m[k] = static_cast<std::byte>((k * 13 + 5 * static_cast<std::size_t>(from) + static_cast<std::size_t>(to)) & 0xff);
      return m;
    };
    std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(n));
    std::vector<std::vector<std::vector<std::byte>>> in(static_cast<std::size_t>(n));
    std::vector<Comm::ConstSegments> send(static_cast<std::size_t>(n));
    std::vector<Comm::Segments> recv(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
      const auto q = static_cast<std::size_t>(r);
      out[q] = bytes(me, r);
      std::size_t at = 0;
      for (const std::size_t s : sizes(me, r)) {
        send[q].push_back(std::span<const std::byte>(out[q]).subspan(at, s));
        at += s;
      }
      for (const std::size_t s : sizes(r, me)) in[q].emplace_back(s);
      for (auto& buffer : in[q]) recv[q].push_back(std::span<std::byte>(buffer));
    }
    world.start_exchange(send, recv).wait();
    for (int r = 0; r < n; ++r) {
      const auto want = bytes(r, me);
      std::vector<std::byte> got;
      for (const auto& buffer : in[static_cast<std::size_t>(r)]) got.insert(got.end(), buffer.begin(), buffer.end());
      EXPECT_EQ(got, want) << "from rank " << r << (large ? ", large" : "");
    }
  }
}

TEST(CommExchangeInFlight, AMovedExchangeIsWaitedForOnceAndAnEmptyOneHasArrived) {
  const Comm world = Comm::world();
  const int n = world.size(), me = world.rank();
  std::vector<std::vector<std::byte>> send(static_cast<std::size_t>(n)), recv(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    send[static_cast<std::size_t>(r)] = message(me, r);
    recv[static_cast<std::size_t>(r)].resize(message(r, me).size());
  }
  PendingExchange outer;
  EXPECT_TRUE(outer.arrived());
  {
    PendingExchange inner = world.start_exchange(send, recv);
    outer = std::move(inner);
  }  // inner, moved from, waits for nothing
  outer.wait_arrived();
  for (int r = 0; r < n; ++r) EXPECT_EQ(recv[static_cast<std::size_t>(r)], message(r, me)) << "from rank " << r;
  outer.wait();
  EXPECT_TRUE(outer.arrived());
}

}  // namespace
}  // namespace sable
