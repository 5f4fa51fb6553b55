// Messages through the node's shared memory (parallel/node_channels.hpp): each round's message
// arrives whole, in its turn, where the receiver puts it; sender and receiver agree on which
// messages a channel carries, the others going by MPI; a sender ahead of its receiver waits for
// the slot, never overwriting a message not yet read. Run by ctest under mpirun on 1–4 ranks
// (one node: every rank shares it).
#include <gtest/gtest.h>

#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include "sable/parallel/comm.hpp"
#include "sable/parallel/node_channels.hpp"

namespace sable {
namespace {

std::size_t size_of(int from, int to) { return 1000 + 37 * static_cast<std::size_t>(from) + 5 * static_cast<std::size_t>(to); }

std::vector<std::byte> message(int from, int to, int round) {
  std::vector<std::byte> m(size_of(from, to));
  for (std::size_t k = 0; k < m.size(); ++k)
    m[k] = static_cast<std::byte>((k * 7 + 11 * static_cast<std::size_t>(from) + 3 * static_cast<std::size_t>(to) +
                                   29 * static_cast<std::size_t>(round)) & 0xff);
  return m;
}

// Rounds of start_exchange with `channels`, each round's message different; true if every message
// of every round arrived as sent.
bool rounds_arrive(const Comm& world, NodeChannels* channels, int rounds) {
  const int n = world.size(), me = world.rank();
  bool all = true;
  for (int round = 0; round < rounds; ++round) {
    std::vector<std::vector<std::byte>> out(static_cast<std::size_t>(n)), in(static_cast<std::size_t>(n));
    std::vector<Comm::ConstSegments> send(static_cast<std::size_t>(n));
    std::vector<Comm::Segments> recv(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
      if (r == me) continue;
      const auto q = static_cast<std::size_t>(r);
      out[q] = message(me, r, round);
      // Two segments each way, cut at different places on the two sides of a channel.
      send[q] = {std::span<const std::byte>(out[q]).first(300), std::span<const std::byte>(out[q]).subspan(300)};
      in[q].resize(size_of(r, me));
      recv[q] = {std::span<std::byte>(in[q]).first(300), std::span<std::byte>(in[q]).subspan(300)};
    }
    PendingExchange x = world.start_exchange(send, recv, channels);
    x.wait_arrived();
    for (int r = 0; r < n; ++r)
      if (r != me && in[static_cast<std::size_t>(r)] != message(r, me, round)) all = false;
  }
  return world.sum(static_cast<std::int64_t>(all ? 0 : 1)) == 0;
}

TEST(NodeChannels, EveryRoundsMessageArrivesWholeAndInItsTurnOnEveryRank) {
  const Comm world = Comm::world();
  const int n = world.size(), me = world.rank();
  std::vector<std::size_t> capacity(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) capacity[static_cast<std::size_t>(r)] = r == me ? 0 : size_of(me, r);
  NodeChannels channels(world, capacity);
  for (int r = 0; r < n; ++r) {
    if (r == me) continue;
    EXPECT_TRUE(channels.carries_to(r, size_of(me, r))) << "to rank " << r;
    EXPECT_TRUE(channels.carries_from(r, size_of(r, me))) << "from rank " << r;
  }
  EXPECT_TRUE(channels.fit(capacity));
  EXPECT_TRUE(rounds_arrive(world, &channels, 7));  // odd: both slots used, the first twice more
}

TEST(NodeChannels, AMessageAboveTheCapacityGoesByMpiAsTheReceiverExpects) {
  const Comm world = Comm::world();
  const int n = world.size(), me = world.rank();
  std::vector<std::size_t> capacity(static_cast<std::size_t>(n)), more(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    capacity[static_cast<std::size_t>(r)] = r == me ? 0 : size_of(me, r) - 1;
    more[static_cast<std::size_t>(r)] = r == me ? 0 : size_of(me, r);
  }
  NodeChannels channels(world, capacity);
  for (int r = 0; r < n; ++r) {
    if (r == me) continue;
    EXPECT_FALSE(channels.carries_to(r, size_of(me, r)));
    EXPECT_FALSE(channels.carries_from(r, size_of(r, me)));
    EXPECT_TRUE(channels.carries_from(r, size_of(r, me) - 1));
  }
  EXPECT_EQ(channels.fit(more), n == 1);  // more than they hold: new channels due
  EXPECT_TRUE(rounds_arrive(world, &channels, 3));
}

TEST(NodeChannels, NoChannelsSetUpFitNothingAndEveryMessageGoesByMpi) {
  const Comm world = Comm::world();
  const int n = world.size();
  NodeChannels none;
  std::vector<std::size_t> bytes(static_cast<std::size_t>(n), 0);
  EXPECT_TRUE(none.fit(bytes));
  if (n > 1) {
    bytes[static_cast<std::size_t>((world.rank() + 1) % n)] = 10;
    EXPECT_FALSE(none.fit(bytes));
    EXPECT_FALSE(none.carries_to((world.rank() + 1) % n, 10));
  }
  EXPECT_TRUE(rounds_arrive(world, &none, 2));
}

TEST(NodeChannels, NothingIsReceivedBeforeTheSenderPublishesIt) {
  const Comm world = Comm::world();
  const int n = world.size(), me = world.rank();
  if (n < 2) GTEST_SKIP() << "needs two ranks";
  std::vector<std::size_t> capacity(static_cast<std::size_t>(n), 0);
  if (me == 0) capacity[1] = 64;
  NodeChannels channels(world, capacity);
  std::vector<std::byte> got(64);
  const std::vector<std::span<std::byte>> into{std::span<std::byte>(got)};
  if (me == 1) {
    EXPECT_FALSE(channels.try_receive(0, into));
  }
  world.barrier();
  const std::vector<std::byte> sent = message(0, 1, 0);
  if (me == 0) {
    const std::vector<std::span<const std::byte>> out{std::span<const std::byte>(sent).first(64)};
    channels.send(1, out);
  }
  world.barrier();
  if (me == 1) {
    EXPECT_TRUE(channels.try_receive(0, into));
    EXPECT_EQ(got, std::vector<std::byte>(sent.begin(), sent.begin() + 64));
    EXPECT_FALSE(channels.try_receive(0, into));  // the next one is not there
  }
}

TEST(NodeChannels, ASenderAheadOfItsReceiverWaitsForTheSlotAndOverwritesNothingUnread) {
  // Rank 0 sends rank 1 six messages back to back, hearing nothing from it; rank 1 starts reading
  // late. With two slots rank 0 must wait at the third until the first is read.
  const Comm world = Comm::world();
  const int n = world.size(), me = world.rank();
  if (n < 2) GTEST_SKIP() << "needs two ranks";
  std::vector<std::size_t> capacity(static_cast<std::size_t>(n), 0);
  if (me == 0) capacity[1] = size_of(0, 1);
  NodeChannels channels(world, capacity);
  constexpr int kMessages = 6;
  bool in_order = true;
  if (me == 0) {
    for (int k = 0; k < kMessages; ++k) {
      const std::vector<std::byte> m = message(0, 1, k);
      const std::vector<std::span<const std::byte>> out{std::span<const std::byte>(m)};
      channels.send(1, out);
    }
  } else if (me == 1) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::vector<std::byte> got(size_of(0, 1));
    const std::vector<std::span<std::byte>> into{std::span<std::byte>(got)};
    for (int k = 0; k < kMessages; ++k) {
      while (!channels.try_receive(0, into)) std::this_thread::yield();
      if (got != message(0, 1, k)) in_order = false;
    }
  }
  EXPECT_TRUE(in_order);
  world.barrier();
}

}  // namespace
}  // namespace sable
