#include "sable/parallel/comm.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "sable/core/error.hpp"
#include "sable/parallel/mpi_comm.hpp"
#include "sable/parallel/node_channels.hpp"

namespace sable {

struct MpiRequests {
  std::vector<MPI_Request> receives, sends;
};

namespace {
const CommHandle kWorld{MPI_COMM_WORLD};
const CommHandle kSelf{MPI_COMM_SELF};
}  // namespace

Comm Comm::world() { return Comm(&kWorld); }
Comm Comm::self() { return Comm(&kSelf); }

int Comm::rank() const {
  int r = 0;
  MPI_Comm_rank(handle_->comm, &r);
  return r;
}

int Comm::size() const {
  int n = 1;
  MPI_Comm_size(handle_->comm, &n);
  return n;
}

int Comm::ranks_on_node() const {
  MPI_Comm node = MPI_COMM_NULL;
  MPI_Comm_split_type(handle_->comm, MPI_COMM_TYPE_SHARED, rank(), MPI_INFO_NULL, &node);
  int n = 1;
  MPI_Comm_size(node, &n);
  MPI_Comm_free(&node);
  return n;
}

bool Comm::any(bool local) const {
  int v = local ? 1 : 0, out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_LOR, handle_->comm);
  return out != 0;
}

double Comm::max(double local) const {
  double out = local;
  MPI_Allreduce(&local, &out, 1, MPI_DOUBLE, MPI_MAX, handle_->comm);
  return out;
}

std::int64_t Comm::sum(std::int64_t local) const {
  std::int64_t out = 0;
  MPI_Allreduce(&local, &out, 1, MPI_INT64_T, MPI_SUM, handle_->comm);
  return out;
}

std::int64_t Comm::max(std::int64_t local) const {
  std::int64_t out = 0;
  MPI_Allreduce(&local, &out, 1, MPI_INT64_T, MPI_MAX, handle_->comm);
  return out;
}

void Comm::sum(std::span<std::int64_t> values) const {
  if (values.empty() || size() == 1) return;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, MPI_SUM, handle_->comm);
}

void Comm::max(std::span<std::int64_t> values) const {
  if (values.empty() || size() == 1) return;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, MPI_MAX, handle_->comm);
}

namespace {
void reduce_doubles(MPI_Comm comm, std::span<double> values, MPI_Op op) {
  int n = 1;
  MPI_Comm_size(comm, &n);
  if (values.empty() || n == 1) return;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, op, comm);
}
}  // namespace

void Comm::sum(std::span<double> values) const { reduce_doubles(handle_->comm, values, MPI_SUM); }
void Comm::min(std::span<double> values) const { reduce_doubles(handle_->comm, values, MPI_MIN); }
void Comm::max(std::span<double> values) const { reduce_doubles(handle_->comm, values, MPI_MAX); }

std::vector<double> Comm::all_gather(double local) const {
  std::vector<double> out(static_cast<std::size_t>(size()), local);
  if (out.size() > 1) MPI_Allgather(&local, 1, MPI_DOUBLE, out.data(), 1, MPI_DOUBLE, handle_->comm);
  return out;
}

namespace {

// ExactSum's words (low and high halves of its 128-bit fixed-point integer, and its non-finite
// flag) added as the integers they are, modulo 2^128 like ExactSum itself, flags or-ed: associative
// and commutative, so any reduction tree over any number of ranks gives the same bits.
void add_exact_words(const std::uint64_t* a, std::uint64_t* b, std::size_t sums) {
  static_assert(ExactSum::kWords == 3);
  for (std::size_t k = 0; k < sums; ++k, a += 3, b += 3) {
    const std::uint64_t lo = a[0] + b[0];
    b[1] = a[1] + b[1] + (lo < a[0] ? 1u : 0u);
    b[0] = lo;
    b[2] = a[2] | b[2];
  }
}

void add_exact_sums(void* in, void* inout, int* len, MPI_Datatype*) {
  add_exact_words(static_cast<const std::uint64_t*>(in), static_cast<std::uint64_t*>(inout), static_cast<std::size_t>(*len));
}

// The verdict's record: kVerdictWords words reduced by their maximum (as signed integers), then
// exact sums. One record is one element of its MPI type, which MPI never splits, so the
// operation learns the sums' count from the type's size.
constexpr std::size_t kVerdictWords = Comm::kVerdictBits + 1;

void verdict_and_sums(void* in, void* inout, int* len, MPI_Datatype* type) {
  int bytes = 0;
  MPI_Type_size(*type, &bytes);
  const auto words = static_cast<std::size_t>(bytes) / sizeof(std::uint64_t);
  const std::size_t sums = (words - kVerdictWords) / (3 * ExactSum::kWords);
  const auto* a = static_cast<const std::uint64_t*>(in);
  auto* b = static_cast<std::uint64_t*>(inout);
  for (int r = 0; r < *len; ++r, a += words, b += words) VerdictRecord::merge(a, b, sums);
}

class WordsOp {
 public:
  WordsOp(int words, MPI_User_function* f) {
    MPI_Type_contiguous(words, MPI_UINT64_T, &type_);
    MPI_Type_commit(&type_);
    MPI_Op_create(f, 1, &op_);
  }
  ~WordsOp() {
    MPI_Op_free(&op_);
    MPI_Type_free(&type_);
  }
  WordsOp(const WordsOp&) = delete;
  WordsOp& operator=(const WordsOp&) = delete;
  MPI_Datatype type() const { return type_; }
  MPI_Op op() const { return op_; }

 private:
  MPI_Datatype type_ = MPI_DATATYPE_NULL;
  MPI_Op op_ = MPI_OP_NULL;
};

std::vector<ExactSum> flatten(std::span<const ExactSum3> values) {
  std::vector<ExactSum> flat;
  flat.reserve(3 * values.size());
  for (const auto& v : values) {
    flat.push_back(v.x);
    flat.push_back(v.y);
    flat.push_back(v.z);
  }
  return flat;
}

void unflatten(std::span<const ExactSum> flat, std::span<ExactSum3> values) {
  for (std::size_t k = 0; k < values.size(); ++k) values[k] = {flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]};
}

// The verdict's flags, checked, and its value as the reduction orders it: no −0 or −NaN.
void check_verdict_bits(unsigned bits) {
  if (bits >> Comm::kVerdictBits != 0) throw std::logic_error("Comm::any_bits_and_max: flags beyond kVerdictBits");
}
double verdict_value(double value) { return std::isnan(value) ? std::abs(value) : (value > 0.0 ? value : 0.0); }

}  // namespace

std::size_t VerdictRecord::words(std::size_t sums) { return kVerdictWords + sums * 3 * ExactSum::kWords; }

void VerdictRecord::write(unsigned bits, double value, std::span<const ExactSum3> sums, std::uint64_t* words) {
  check_verdict_bits(bits);
  const double v = verdict_value(value);
  // One word per flag, whose maximum is the or, and the value's bits: for doubles ≥ 0 (and a
  // NaN of positive sign, which then wins) the integers order as the values do.
  // Then each sum's x, y, z words, as sum() lays them out.
  for (int b = 0; b < Comm::kVerdictBits; ++b) words[b] = (bits >> b) & 1u;
  words[Comm::kVerdictBits] = std::bit_cast<std::uint64_t>(v);
  for (std::size_t k = 0; k < sums.size(); ++k) {
    std::uint64_t* w = words + kVerdictWords + k * 3 * ExactSum::kWords;
    sums[k].x.to_words(w);
    sums[k].y.to_words(w + ExactSum::kWords);
    sums[k].z.to_words(w + 2 * ExactSum::kWords);
  }
}

void VerdictRecord::merge(const std::uint64_t* in, std::uint64_t* inout, std::size_t sums) {
  for (std::size_t k = 0; k < kVerdictWords; ++k)
    inout[k] = static_cast<std::uint64_t>(std::max(static_cast<std::int64_t>(in[k]), static_cast<std::int64_t>(inout[k])));
  add_exact_words(in + kVerdictWords, inout + kVerdictWords, 3 * sums);
}

Comm::BitsAndMax VerdictRecord::read(const std::uint64_t* words, std::span<ExactSum3> sums) {
  Comm::BitsAndMax out;
  for (int b = 0; b < Comm::kVerdictBits; ++b) out.bits |= words[b] != 0 ? 1u << b : 0u;
  out.max = std::bit_cast<double>(words[Comm::kVerdictBits]);
  for (std::size_t k = 0; k < sums.size(); ++k) {
    const std::uint64_t* w = words + kVerdictWords + k * 3 * ExactSum::kWords;
    ExactSum3 total;
    total.x.add_words(w);
    total.y.add_words(w + ExactSum::kWords);
    total.z.add_words(w + 2 * ExactSum::kWords);
    sums[k] = total;
  }
  return out;
}

Comm::BitsAndMax Comm::any_bits_and_max(unsigned bits, double value, std::span<ExactSum3> sums) const {
  if (size() == 1) {  // every step of a one-rank run: no record to build
    check_verdict_bits(bits);
    return {bits, verdict_value(value)};
  }
  std::vector<std::uint64_t> words(VerdictRecord::words(sums.size()));
  VerdictRecord::write(bits, value, sums, words.data());
  if (sums.empty()) {
    MPI_Allreduce(MPI_IN_PLACE, words.data(), static_cast<int>(kVerdictWords), MPI_INT64_T, MPI_MAX, handle_->comm);
  } else {
    const WordsOp reduce(static_cast<int>(words.size()), &verdict_and_sums);
    MPI_Allreduce(MPI_IN_PLACE, words.data(), 1, reduce.type(), reduce.op(), handle_->comm);
  }
  return VerdictRecord::read(words.data(), sums);
}

void Comm::sum(std::span<ExactSum> values) const {
  const int n = size();
  if (values.empty() || n == 1) return;
  // One reduction (log P messages of the values' size), not a gather of every rank's words: the
  // wall resultants are summed every step, and an all-gather would grow with P.
  std::vector<std::uint64_t> words(values.size() * ExactSum::kWords);
  for (std::size_t k = 0; k < values.size(); ++k) values[k].to_words(words.data() + k * ExactSum::kWords);
  const WordsOp add(ExactSum::kWords, &add_exact_sums);
  MPI_Allreduce(MPI_IN_PLACE, words.data(), static_cast<int>(values.size()), add.type(), add.op(), handle_->comm);
  for (std::size_t k = 0; k < values.size(); ++k) {
    ExactSum s;
    s.add_words(words.data() + k * ExactSum::kWords);
    values[k] = s;
  }
}

void Comm::sum(std::span<ExactSum3> values) const {
  std::vector<ExactSum> flat = flatten(values);
  sum(std::span<ExactSum>(flat));
  unflatten(flat, values);
}

std::vector<std::vector<std::byte>> Comm::exchange(const std::vector<std::vector<std::byte>>& send) const {
  const int n = size();
  if (static_cast<int>(send.size()) != n) throw RunError("Comm::exchange: one buffer per rank expected");
  std::vector<std::vector<std::byte>> recv(static_cast<std::size_t>(n));
  if (n == 1) {
    recv[0] = send[0];
    return recv;
  }
  std::vector<long long> send_bytes(static_cast<std::size_t>(n)), recv_bytes(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) send_bytes[static_cast<std::size_t>(r)] = static_cast<long long>(send[static_cast<std::size_t>(r)].size());
  MPI_Alltoall(send_bytes.data(), 1, MPI_LONG_LONG, recv_bytes.data(), 1, MPI_LONG_LONG, handle_->comm);
  for (int r = 0; r < n; ++r) recv[static_cast<std::size_t>(r)].resize(static_cast<std::size_t>(recv_bytes[static_cast<std::size_t>(r)]));
  exchange(send, recv);
  return recv;
}

void Comm::exchange(const std::vector<std::vector<std::byte>>& send, std::vector<std::vector<std::byte>>& recv) const {
  start_exchange(send, recv).wait();
}

PendingExchange Comm::start_exchange(const std::vector<std::vector<std::byte>>& send,
                                     std::vector<std::vector<std::byte>>& recv) const {
  if (size() == 1 && send.size() == 1 && recv.size() == 1) {
    recv[0] = send[0];  // sized to what it sends itself
    return {};
  }
  // One segment a message: pieces of the whole message, as before segments existed.
  std::vector<ConstSegments> send_segments(send.size());
  std::vector<Segments> recv_segments(recv.size());
  for (std::size_t r = 0; r < send.size(); ++r) send_segments[r] = {std::span<const std::byte>(send[r])};
  for (std::size_t r = 0; r < recv.size(); ++r) recv_segments[r] = {std::span<std::byte>(recv[r])};
  return start_exchange(send_segments, recv_segments);
}

namespace {

// The pieces of one message, segment after segment: eager pieces of at most kEagerPieceBytes if
// the message is within kEagerPiecesUpTo in all, else each segment whole. Empty segments send
// nothing. post(data, bytes).
template <class Span, class Post>
void for_each_piece(const std::vector<Span>& segments, Post&& post) {
  std::size_t total = 0;
  for (const auto& s : segments) total += s.size();
  const bool eager = total <= Comm::kEagerPiecesUpTo;
  for (const auto& s : segments) {
    const std::size_t piece = eager ? Comm::kEagerPieceBytes : s.size();
    for (std::size_t at = 0; at < s.size(); at += piece) post(s.data() + at, std::min(piece, s.size() - at));
  }
}

}  // namespace

PendingExchange Comm::start_exchange(const std::vector<ConstSegments>& send, std::vector<Segments>& recv,
                                     NodeChannels* channels) const {
  const int n = size();
  if (static_cast<int>(send.size()) != n || static_cast<int>(recv.size()) != n)
    throw RunError("Comm::exchange: one buffer per rank expected");
  if (n == 1) {
    // The message to itself, copied segment into segment as the bytes run.
    std::size_t bytes = 0, got = 0;
    for (const auto& s : send[0]) bytes += s.size();
    for (const auto& s : recv[0]) got += s.size();
    if (bytes != got) throw RunError("Comm::exchange: a message to itself of another size (internal error)");
    std::size_t k = 0, at = 0;
    for (const auto& s : send[0])
      for (std::size_t done = 0; done < s.size();) {
        while (at == recv[0][k].size()) {
          ++k;
          at = 0;
        }
        const std::size_t len = std::min(s.size() - done, recv[0][k].size() - at);
        std::memcpy(recv[0][k].data() + at, s.data() + done, len);
        done += len;
        at += len;
      }
    return {};
  }
  // Point to point: only ranks with something to say talk. One tag: the pieces arrive in order.
  auto total = [](const auto& segments) {
    std::size_t bytes = 0;
    for (const auto& s : segments) bytes += s.size();
    return bytes;
  };
  auto mpi = std::make_unique<MpiRequests>();
  std::vector<MPI_Request>& receives = mpi->receives;
  std::vector<MPI_Request>& sends = mpi->sends;
  std::vector<PendingExchange::FromChannel> shared;
  for (int r = 0; r < n; ++r) {
    const auto& into = recv[static_cast<std::size_t>(r)];
    if (channels != nullptr && channels->carries_from(r, total(into))) {
      shared.push_back({r, std::span<const std::span<std::byte>>(into)});
      continue;
    }
    for_each_piece(into, [&](std::byte* data, std::size_t len) {
      receives.emplace_back();
      MPI_Irecv(data, static_cast<int>(len), MPI_BYTE, r, 7, handle_->comm, &receives.back());
    });
  }
  for (int r = 0; r < n; ++r) {
    const auto& out = send[static_cast<std::size_t>(r)];
    if (channels != nullptr && channels->carries_to(r, total(out))) {
      channels->send(r, out);
      continue;
    }
    for_each_piece(out, [&](const std::byte* data, std::size_t len) {
      sends.emplace_back();
      MPI_Isend(data, static_cast<int>(len), MPI_BYTE, r, 7, handle_->comm, &sends.back());
    });
  }
  if (receives.empty() && sends.empty()) mpi.reset();
  return PendingExchange(std::move(mpi), channels, std::move(shared));
}

PendingExchange::PendingExchange() = default;

PendingExchange::PendingExchange(std::unique_ptr<MpiRequests> requests, NodeChannels* channels,
                                 std::vector<FromChannel> shared)
    : mpi_(std::move(requests)), channels_(channels), shared_(std::move(shared)) {}

PendingExchange::~PendingExchange() { wait(); }

PendingExchange::PendingExchange(PendingExchange&& o) noexcept
    : mpi_(std::move(o.mpi_)), channels_(std::exchange(o.channels_, nullptr)), shared_(std::exchange(o.shared_, {})) {}

PendingExchange& PendingExchange::operator=(PendingExchange&& o) noexcept {
  if (this != &o) {
    wait();
    mpi_ = std::move(o.mpi_);
    channels_ = std::exchange(o.channels_, nullptr);
    shared_ = std::exchange(o.shared_, {});
  }
  return *this;
}

bool PendingExchange::shared_arrived() {
  std::erase_if(shared_, [this](const FromChannel& m) { return channels_->try_receive(m.from, m.into); });
  return shared_.empty();
}

bool PendingExchange::arrived() {
  const bool shared = shared_.empty() || shared_arrived();
  if (!mpi_ || mpi_->receives.empty()) return shared;
  auto& receives = mpi_->receives;
  int done = 0;
  MPI_Testall(static_cast<int>(receives.size()), receives.data(), &done, MPI_STATUSES_IGNORE);
  if (done != 0) receives.clear();
  return shared && done != 0;
}

void PendingExchange::wait_arrived() {
  // The channels' messages are polled (with the MPI ones progressing meanwhile), then MPI's are
  // waited for.
  poll_until([this] { return shared_.empty() || arrived(); }, channels_ == nullptr || channels_->waits_yield());
  if (!mpi_ || mpi_->receives.empty()) return;
  auto& receives = mpi_->receives;
  MPI_Waitall(static_cast<int>(receives.size()), receives.data(), MPI_STATUSES_IGNORE);
  receives.clear();
}

void PendingExchange::wait() {
  wait_arrived();
  if (!mpi_ || mpi_->sends.empty()) return;
  auto& sends = mpi_->sends;
  MPI_Waitall(static_cast<int>(sends.size()), sends.data(), MPI_STATUSES_IGNORE);
  sends.clear();
}

void Comm::broadcast(std::vector<int>& values, int root) const {
  if (size() == 1) return;
  long long n = static_cast<long long>(values.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, root, handle_->comm);
  values.resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(values.data(), static_cast<int>(n), MPI_INT, root, handle_->comm);
}

void Comm::broadcast(std::string& text, int root) const {
  if (size() == 1) return;
  long long n = static_cast<long long>(text.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, root, handle_->comm);
  text.resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, root, handle_->comm);
}

void Comm::barrier() const { MPI_Barrier(handle_->comm); }

MpiSession::MpiSession(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

}  // namespace sable
