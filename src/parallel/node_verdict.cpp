#include "sable/parallel/node_verdict.hpp"

#include <cstring>
#include <utility>

namespace sable {

namespace {

constexpr std::size_t kLineWords = kCacheLine / sizeof(std::uint64_t);  // the round's number has its own line

std::atomic_ref<std::uint64_t> round_of(std::byte* segment) { return shared_word(segment); }

std::uint64_t* record(std::byte* segment, std::size_t record_words, std::uint64_t round) {
  return reinterpret_cast<std::uint64_t*>(segment) + kLineWords + (round & 1) * record_words;
}

}  // namespace

NodeVerdict::NodeVerdict(const Comm& comm, std::size_t max_sums, bool use) : comm_(comm), max_sums_(max_sums) {
  const int n = comm.size();
  if (!use || n < 2 || n > kMostRanks) return;
  group_ = NodeGroup(comm);
  if (comm.any(group_.size() != n)) {  // not every rank on this one node
    group_ = NodeGroup();
    return;
  }
  const std::size_t words = VerdictRecord::words(max_sums);
  record_words_ = whole_lines(words * sizeof(std::uint64_t)) / sizeof(std::uint64_t);
  window_ = SharedWindow(group_, (kLineWords + 2 * record_words_) * sizeof(std::uint64_t));
  std::memset(window_.mine(), 0, kLineWords * sizeof(std::uint64_t));
  for (int r = 0; r < n; ++r) segments_.push_back(window_.of(group_.rank_of(r)));
  window_.settle(group_);
}

NodeVerdict& NodeVerdict::operator=(NodeVerdict&& o) noexcept {
  if (this != &o) {
    window_ = std::move(o.window_);
    group_ = std::move(o.group_);
    comm_ = o.comm_;
    max_sums_ = o.max_sums_;
    record_words_ = std::exchange(o.record_words_, 0);
    round_ = o.round_;
    segments_ = std::move(o.segments_);
    merged_ = std::move(o.merged_);
  }
  return *this;
}

Comm::BitsAndMax NodeVerdict::any_bits_and_max(unsigned bits, double value, std::span<ExactSum3> sums) {
  if (record_words_ == 0 || sums.size() > max_sums_) return comm_.any_bits_and_max(bits, value, sums);
  const std::uint64_t k = ++round_;
  const std::size_t words = VerdictRecord::words(sums.size());
  std::uint64_t* mine = record(window_.mine(), record_words_, k);
  VerdictRecord::write(bits, value, sums, mine);
  round_of(window_.mine()).store(k, std::memory_order_release);
  // Merged into a copy: the others read this rank's record of the round meanwhile.
  merged_.assign(mine, mine + words);
  const int me = comm_.rank();
  for (int r = 0; r < static_cast<int>(segments_.size()); ++r) {
    if (r == me) continue;
    std::byte* theirs = segments_[static_cast<std::size_t>(r)];
    poll_until([theirs, k] { return round_of(theirs).load(std::memory_order_acquire) >= k; }, group_.waits_yield());
    VerdictRecord::merge(record(theirs, record_words_, k), merged_.data(), sums.size());
  }
  return VerdictRecord::read(merged_.data(), sums);
}

}  // namespace sable
