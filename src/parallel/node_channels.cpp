#include "sable/parallel/node_channels.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <thread>
#include <utility>

namespace sable {

namespace {

constexpr std::size_t kLine = 64;            // a cache line: the two counters never share one
constexpr std::size_t kHeader = 2 * kLine;   // published, then read
constexpr std::size_t kSpinsBeforeYield = 256;

std::size_t round_up(std::size_t bytes) { return (bytes + kLine - 1) / kLine * kLine; }

std::atomic_ref<std::uint64_t> counter(std::byte* header, int which) {
  return std::atomic_ref<std::uint64_t>(*reinterpret_cast<std::uint64_t*>(header + static_cast<std::size_t>(which) * kLine));
}

constexpr int kPublished = 0, kRead = 1;

}  // namespace

NodeChannels::NodeChannels(const Comm& comm, std::span<const std::size_t> capacity) {
  const int n = comm.size(), me = comm.rank();
  if (static_cast<int>(capacity.size()) != n)
    throw std::logic_error("NodeChannels: one capacity per rank expected");
  MPI_Comm_split_type(comm.raw(), MPI_COMM_TYPE_SHARED, me, MPI_INFO_NULL, &node_);
  // Each rank of comm on this node, by its rank here.
  MPI_Group all = MPI_GROUP_NULL, here = MPI_GROUP_NULL;
  MPI_Comm_group(comm.raw(), &all);
  MPI_Comm_group(node_, &here);
  std::vector<int> ranks(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) ranks[static_cast<std::size_t>(r)] = r;
  node_rank_.assign(static_cast<std::size_t>(n), MPI_UNDEFINED);
  MPI_Group_translate_ranks(all, n, ranks.data(), here, node_rank_.data());
  MPI_Group_free(&all);
  MPI_Group_free(&here);
  for (int& r : node_rank_)
    if (r == MPI_UNDEFINED) r = -1;

  // This rank's segment: a channel per rank on the node it sends to, in rank order.
  out_.assign(static_cast<std::size_t>(n), {});
  in_.assign(static_cast<std::size_t>(n), {});
  std::vector<std::uint64_t> offered(2 * static_cast<std::size_t>(n), 0);  // per rank: offset, capacity
  std::size_t size = 0;
  for (int r = 0; r < n; ++r) {
    const auto q = static_cast<std::size_t>(r);
    if (r == me || node_rank_[q] < 0 || capacity[q] == 0) continue;
    out_[q].capacity = capacity[q];
    out_[q].stride = round_up(capacity[q]);
    offered[2 * q] = size;
    offered[2 * q + 1] = capacity[q];
    size += kHeader + 2 * out_[q].stride;
  }
  MPI_Info info = MPI_INFO_NULL;
  MPI_Info_create(&info);
  MPI_Info_set(info, "alloc_shared_noncontig", "true");  // each segment on its owner's memory
  std::byte* base = nullptr;
  MPI_Win_allocate_shared(static_cast<MPI_Aint>(size), 1, info, node_, &base, &window_);
  MPI_Info_free(&info);
  MPI_Win_lock_all(MPI_MODE_NOCHECK, window_);
  for (int r = 0; r < n; ++r) {
    const auto q = static_cast<std::size_t>(r);
    if (out_[q].capacity == 0) continue;
    out_[q].header = base + offered[2 * q];
    out_[q].slots = out_[q].header + kHeader;
    std::memset(out_[q].header, 0, kHeader);
  }
  // Where each sender keeps this rank's channel.
  std::vector<std::uint64_t> told(2 * static_cast<std::size_t>(n), 0);
  MPI_Alltoall(offered.data(), 2, MPI_UINT64_T, told.data(), 2, MPI_UINT64_T, comm.raw());
  for (int r = 0; r < n; ++r) {
    const auto q = static_cast<std::size_t>(r);
    if (told[2 * q + 1] == 0) continue;
    MPI_Aint bytes = 0;
    int unit = 0;
    std::byte* theirs = nullptr;
    MPI_Win_shared_query(window_, node_rank_[q], &bytes, &unit, &theirs);
    in_[q].capacity = static_cast<std::size_t>(told[2 * q + 1]);
    in_[q].stride = round_up(in_[q].capacity);
    in_[q].header = theirs + told[2 * q];
    in_[q].slots = in_[q].header + kHeader;
  }
  // The zeroed counters are seen by every rank before anyone sends.
  MPI_Win_sync(window_);
  MPI_Barrier(node_);
  MPI_Win_sync(window_);
}

NodeChannels::NodeChannels(NodeChannels&& o) noexcept
    : node_(std::exchange(o.node_, MPI_COMM_NULL)),
      window_(std::exchange(o.window_, MPI_WIN_NULL)),
      node_rank_(std::move(o.node_rank_)),
      out_(std::move(o.out_)),
      in_(std::move(o.in_)) {}

NodeChannels& NodeChannels::operator=(NodeChannels&& o) noexcept {
  if (this != &o) {
    release();
    node_ = std::exchange(o.node_, MPI_COMM_NULL);
    window_ = std::exchange(o.window_, MPI_WIN_NULL);
    node_rank_ = std::move(o.node_rank_);
    out_ = std::move(o.out_);
    in_ = std::move(o.in_);
  }
  return *this;
}

NodeChannels::~NodeChannels() { release(); }

void NodeChannels::release() noexcept {
  if (window_ == MPI_WIN_NULL) return;
  if (std::uncaught_exceptions() == 0) {
    MPI_Win_unlock_all(window_);
    MPI_Win_free(&window_);
    MPI_Comm_free(&node_);
  }
  window_ = MPI_WIN_NULL;
  node_ = MPI_COMM_NULL;
  out_.clear();
  in_.clear();
}

bool NodeChannels::carries_to(int r, std::size_t bytes) const {
  const auto q = static_cast<std::size_t>(r);
  return bytes > 0 && q < out_.size() && bytes <= out_[q].capacity;
}

bool NodeChannels::carries_from(int r, std::size_t bytes) const {
  const auto q = static_cast<std::size_t>(r);
  return bytes > 0 && q < in_.size() && bytes <= in_[q].capacity;
}

std::size_t NodeChannels::capacity_to(int r) const {
  const auto q = static_cast<std::size_t>(r);
  return q < out_.size() ? out_[q].capacity : 0;
}

bool NodeChannels::fit(std::span<const std::size_t> bytes) const {
  for (std::size_t q = 0; q < bytes.size(); ++q) {
    if (bytes[q] == 0) continue;
    if (q >= node_rank_.size()) return false;  // not set up for these ranks
    if (node_rank_[q] >= 0 && bytes[q] > out_[q].capacity) return false;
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
  for (std::size_t spins = 0; counter(c.header, kRead).load(std::memory_order_acquire) + 2 < k; ++spins)
    if (spins >= kSpinsBeforeYield) std::this_thread::yield();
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
