#include "sable/parallel/node_channels.hpp"
#include "sable/parallel/mpi_comm.hpp"

#include <cstring>
#include <stdexcept>
#include <utility>

namespace sable {

namespace {

constexpr std::size_t kHeader = 2 * kCacheLine;  // published, then read: a line each

std::atomic_ref<std::uint64_t> counter(std::byte* header, int which) {
  return shared_word(header + static_cast<std::size_t>(which) * kCacheLine);
}

constexpr int kPublished = 0, kRead = 1;

}  // namespace

NodeChannels::NodeChannels(const Comm& comm, std::span<const std::size_t> capacity) : group_(comm) {
  const int n = comm.size(), me = comm.rank();
  if (static_cast<int>(capacity.size()) != n) throw std::logic_error("NodeChannels: one capacity per rank expected");
  // This rank's segment: a channel per rank on the node it sends to, in rank order.
  out_.assign(static_cast<std::size_t>(n), {});
  in_.assign(static_cast<std::size_t>(n), {});
  std::vector<std::uint64_t> offered(2 * static_cast<std::size_t>(n), 0);  // per rank: offset, capacity
  std::size_t size = 0;
  for (int r = 0; r < n; ++r) {
    const auto q = static_cast<std::size_t>(r);
    if (r == me || !group_.holds(r) || capacity[q] == 0) continue;
    out_[q].capacity = capacity[q];
    out_[q].stride = whole_lines(capacity[q]);
    offered[2 * q] = size;
    offered[2 * q + 1] = capacity[q];
    size += kHeader + 2 * out_[q].stride;
  }
  window_ = SharedWindow(group_, size);
  for (auto& c : out_) {
    if (c.capacity == 0) continue;
    c.header = window_.mine() + offered[2 * static_cast<std::size_t>(&c - out_.data())];
    c.slots = c.header + kHeader;
    std::memset(c.header, 0, kHeader);
  }
  // Where each sender keeps this rank's channel.
  std::vector<std::uint64_t> told(2 * static_cast<std::size_t>(n), 0);
  MPI_Alltoall(offered.data(), 2, MPI_UINT64_T, told.data(), 2, MPI_UINT64_T, mpi_comm(comm));
  for (int r = 0; r < n; ++r) {
    const auto q = static_cast<std::size_t>(r);
    if (told[2 * q + 1] == 0) continue;
    in_[q].capacity = static_cast<std::size_t>(told[2 * q + 1]);
    in_[q].stride = whole_lines(in_[q].capacity);
    in_[q].header = window_.of(group_.rank_of(r)) + told[2 * q];
    in_[q].slots = in_[q].header + kHeader;
  }
  window_.settle(group_);  // the zeroed counters are seen by every rank before anyone sends
}

NodeChannels& NodeChannels::operator=(NodeChannels&& o) noexcept {
  if (this != &o) {
    window_ = std::move(o.window_);
    group_ = std::move(o.group_);
    out_ = std::move(o.out_);
    in_ = std::move(o.in_);
  }
  return *this;
}

bool NodeChannels::carries_to(int r, std::size_t bytes) const {
  const auto q = static_cast<std::size_t>(r);
  return bytes > 0 && q < out_.size() && bytes <= out_[q].capacity;
}

bool NodeChannels::carries_from(int r, std::size_t bytes) const {
  const auto q = static_cast<std::size_t>(r);
  return bytes > 0 && q < in_.size() && bytes <= in_[q].capacity;
}

bool NodeChannels::fit(std::span<const std::size_t> bytes) const {
  for (std::size_t q = 0; q < bytes.size(); ++q) {
    if (bytes[q] == 0) continue;
    if (!group_.set_up() || q >= out_.size()) return false;  // not set up for these ranks
    if (group_.holds(static_cast<int>(q)) && bytes[q] > out_[q].capacity) return false;
  }
  return true;
}

void NodeChannels::send(int r, std::span<const std::span<const std::byte>> segments) {
  std::size_t bytes = 0;
  for (const auto& s : segments) bytes += s.size();
  if (!carries_to(r, bytes)) throw std::logic_error("NodeChannels::send: the message does not fit the channel");
  Channel& c = out_[static_cast<std::size_t>(r)];
  const std::uint64_t k = c.count + 1;
  // The slot's last message, k - 2, read (see the header: with Halo's start/finish it always is).
  poll_until([&c, k] { return counter(c.header, kRead).load(std::memory_order_acquire) + 2 >= k; },
             group_.waits_yield());
  std::byte* slot = c.slots + (k & 1) * c.stride;
  for (const auto& s : segments) {
    if (!s.empty()) std::memcpy(slot, s.data(), s.size());
    slot += s.size();
  }
  counter(c.header, kPublished).store(k, std::memory_order_release);
  c.count = k;
}

bool NodeChannels::try_receive(int r, std::span<const std::span<std::byte>> segments) {
  std::size_t bytes = 0;
  for (const auto& s : segments) bytes += s.size();
  if (!carries_from(r, bytes)) throw std::logic_error("NodeChannels::try_receive: the message does not fit the channel");
  Channel& c = in_[static_cast<std::size_t>(r)];
  const std::uint64_t k = c.count + 1;
  if (counter(c.header, kPublished).load(std::memory_order_acquire) < k) return false;
  const std::byte* slot = c.slots + (k & 1) * c.stride;
  for (const auto& s : segments) {
    if (!s.empty()) std::memcpy(s.data(), slot, s.size());
    slot += s.size();
  }
  counter(c.header, kRead).store(k, std::memory_order_release);
  c.count = k;
  return true;
}

}  // namespace sable
