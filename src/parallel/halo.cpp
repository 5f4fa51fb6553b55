#include "sable/parallel/halo.hpp"

#include <algorithm>
#include <array>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "sable/neighbor/cell_binning.hpp"
#include "sable/parallel/particle_packing.hpp"

namespace sable {

namespace {

void put_entries(ByteWriter& out, const HistoryArchive& a, const std::vector<std::size_t>& which) {
  out.put(static_cast<std::uint64_t>(which.size()));
  const auto w = static_cast<std::size_t>(a.width());
  for (const std::size_t e : which) {
    out.put(a.keys()[e]);
    out.put_bytes(a.states().data() + e * w, w * sizeof(double));
  }
}

void get_entries(ByteReader& in, HistoryArchive& a) {
  const auto n = in.get<std::uint64_t>();
  std::vector<double> s(static_cast<std::size_t>(a.width()));
  for (std::uint64_t e = 0; e < n; ++e) {
    const auto key = in.get<HistoryKey>();
    in.get_bytes(s.data(), s.size() * sizeof(double));
    a.add(key, s.data());
  }
}

}  // namespace

Halo::Halo(const Comm& comm, const CellGrid& grid, const SearchRange& range, double rebalance_threshold, int block_edge,
           bool node_channels)
    : comm_(comm),
      grid_(grid),
      range_(range),
      decomp_(grid, comm.size(), block_edge),
      threshold_(rebalance_threshold),
      use_channels_(node_channels) {}

void Halo::drop_ghosts(ParticleStore& p) {
  if (update_started_) throw std::logic_error("Halo::drop_ghosts: a ghost update is in flight");
  update_.wait();
  p.resize(p.owned());
}

std::vector<std::int64_t> Halo::block_work(const ParticleStore& p) const {
  // Work of a grain: itself plus its contacts (each contact counted at both grains, as the force
  // loop of either rank evaluates it).
  std::vector<std::int64_t> work(decomp_.blocks(), 0);
  for (std::size_t i = 0; i < p.owned(); ++i)
    work[static_cast<std::size_t>(decomp_.block_of_cell(grid_.index(p.position[i])))] += 1 + p.contact_count[i];
  comm_.sum(std::span<std::int64_t>(work));
  return work;
}

void Halo::repartition_with_shares(std::vector<double> shares) {
  if (!active()) return;
  asked_shares_ = normalized_shares(shares, comm_.size());
}

void Halo::migrate(ParticleStore& p, HistoryArchives& history) {
  if (!active()) return;
  const int nr = comm_.size(), me = comm_.rank();
  const auto work = block_work(p);
  stats_.imbalance = decomp_.partitioned() ? decomp_.imbalance(work) : 0.0;
  // Repartition above the threshold, unless the last partition was no better than this (METIS
  // cannot always reach the threshold, and repartitioning at every rebuild would thrash).
  const bool asked = !asked_shares_.empty();
  if (!decomp_.partitioned() || asked || (stats_.imbalance > threshold_ && stats_.imbalance > 1.05 * balanced_to_)) {
    const std::vector<double> shares = asked ? std::move(asked_shares_) : decomp_.shares();
    asked_shares_.clear();
    decomp_.partition(work, comm_, shares);
    ++stats_.repartitions;
    if (asked) ++stats_.speed_repartitions;
    stats_.imbalance = decomp_.imbalance(work);
    balanced_to_ = stats_.imbalance;
  }

  // Destination of every owned particle.
  const std::size_t n = p.owned();
  std::vector<int> dest(n);
  std::unordered_map<std::int64_t, int> leaving;
  std::vector<std::vector<std::uint32_t>> out(static_cast<std::size_t>(nr));
  for (std::size_t i = 0; i < n; ++i) {
    dest[i] = decomp_.owner_of_cell(grid_.index(p.position[i]));
    if (dest[i] != me) {
      out[static_cast<std::size_t>(dest[i])].push_back(static_cast<std::uint32_t>(i));
      leaving.emplace(p.id[i], dest[i]);
    }
  }
  // History entries that go with the leaving particles (to each rank one of their grains goes to).
  std::vector<std::vector<std::size_t>> pair_entries(static_cast<std::size_t>(nr)), wall_entries(static_cast<std::size_t>(nr));
  if (!leaving.empty()) {
    const auto& keys = history.pairs.keys();
    for (std::size_t e = 0; e < keys.size(); ++e) {
      const auto a = leaving.find(keys[e].a), b = leaving.find(keys[e].b);
      if (a != leaving.end()) pair_entries[static_cast<std::size_t>(a->second)].push_back(e);
      if (b != leaving.end() && (a == leaving.end() || a->second != b->second))
        pair_entries[static_cast<std::size_t>(b->second)].push_back(e);
    }
    const auto& wkeys = history.walls.keys();
    for (std::size_t e = 0; e < wkeys.size(); ++e) {
      const auto a = leaving.find(wkeys[e].a);
      if (a != leaving.end()) wall_entries[static_cast<std::size_t>(a->second)].push_back(e);
    }
  }
  std::vector<std::vector<std::byte>> send(static_cast<std::size_t>(nr));
  for (int r = 0; r < nr; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    if (r == me) continue;
    ByteWriter w(send[ru]);
    w.put(static_cast<std::uint64_t>(out[ru].size()));
    for (const auto i : out[ru]) pack_particle(p, i, Carry::all, w);
    put_entries(w, history.pairs, pair_entries[ru]);
    put_entries(w, history.walls, wall_entries[ru]);
  }
  const auto recv = comm_.exchange(send);

  // Keep the staying particles (in their order), then append the arrivals in rank order.
  std::vector<std::uint32_t> keep;
  keep.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (dest[i] == me) keep.push_back(static_cast<std::uint32_t>(i));
  std::int64_t left = static_cast<std::int64_t>(n - keep.size());
  p.permute(keep);
  p.set_owned(keep.size());
  for (int r = 0; r < nr; ++r) {
    if (r == me) continue;
    const auto& buf = recv[static_cast<std::size_t>(r)];
    if (buf.empty()) continue;
    ByteReader in(buf);
    const auto count = in.get<std::uint64_t>();
    const std::size_t at = p.size();
    p.resize(at + count);
    for (std::uint64_t k = 0; k < count; ++k) unpack_particle(p, at + k, Carry::all, in);
    p.set_owned(p.size());
    get_entries(in, history.pairs);
    get_entries(in, history.walls);
  }
  history.pairs.sort();
  history.walls.sort();
  stats_.migrated += comm_.sum(left);
}

void Halo::build_ghosts(ParticleStore& p, const CellGrid& traversal) {
  if (!active()) return;
  const int nr = comm_.size(), me = comm_.rank();
  const std::size_t n = p.owned();
  send_.assign(static_cast<std::size_t>(nr), {});
  recv_.assign(static_cast<std::size_t>(nr), {});
  // A particle is a ghost on every other rank owning a cell within its search span (the next
  // cells for a one-size sample).
  std::vector<int> ranks;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = grid_.coords(p.position[i]);
    const int s = range_.span(p.radius[i]);
    ranks.clear();
    for (int dz = -s; dz <= s; ++dz)
      for (int dy = -s; dy <= s; ++dy)
        for (int dx = -s; dx <= s; ++dx) {
          const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
          if (!grid_.contains(x, y, z)) continue;
          const int r = decomp_.owner_of_cell(grid_.index(x, y, z));
          if (r != me && std::find(ranks.begin(), ranks.end(), r) == ranks.end()) ranks.push_back(r);
        }
    for (const int r : ranks) send_[static_cast<std::size_t>(r)].push_back(static_cast<std::uint32_t>(i));
  }
  std::vector<std::vector<std::byte>> send(static_cast<std::size_t>(nr));
  for (int r = 0; r < nr; ++r) pack_fields(p, send_[static_cast<std::size_t>(r)], Carry::ghost_build, send[static_cast<std::size_t>(r)]);
  const auto recv = comm_.exchange(send);
  const std::size_t per = packed_bytes(p, Carry::ghost_build);
  // Arrivals in rank order; slot_of[k] is where the k-th arrival ends up after sorting.
  std::vector<std::size_t> from_rank_begin(static_cast<std::size_t>(nr) + 1, n);
  for (int r = 0; r < nr; ++r) {
    const auto& buf = recv[static_cast<std::size_t>(r)];
    const std::size_t count = r == me ? 0 : buf.size() / per;
    const std::size_t at = p.size();
    from_rank_begin[static_cast<std::size_t>(r)] = at;
    p.resize(at + count);
    if (count > 0) {
      std::vector<std::uint32_t> slots(count);
      std::iota(slots.begin(), slots.end(), static_cast<std::uint32_t>(at));
      unpack_fields(p, slots, Carry::ghost_build, buf);
    }
  }
  from_rank_begin[static_cast<std::size_t>(nr)] = p.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  const auto ghosts = cell_order(traversal, p, n, p.size());
  order.insert(order.end(), ghosts.begin(), ghosts.end());
  p.permute(order);
  std::vector<std::uint32_t> slot_of(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) slot_of[order[k]] = static_cast<std::uint32_t>(k);
  for (int r = 0; r < nr; ++r)
    for (std::size_t a = from_rank_begin[static_cast<std::size_t>(r)]; a < from_rank_begin[static_cast<std::size_t>(r) + 1]; ++a)
      recv_[static_cast<std::size_t>(r)].push_back(slot_of[a]);
  in_place_.assign(static_cast<std::size_t>(nr), 0);
  std::int64_t in_place = 0;
  for (std::size_t r = 0; r < recv_.size(); ++r) {
    const auto& slots = recv_[r];
    bool run = !slots.empty();
    for (std::size_t k = 1; k < slots.size() && run; ++k) run = slots[k] == slots[0] + k;
    in_place_[r] = run ? 1 : 0;
    if (run) in_place += static_cast<std::int64_t>(slots.size());
  }
  const std::int64_t through_channels = fit_channels(p);
  std::array<std::int64_t, 4> counts{static_cast<std::int64_t>(n), static_cast<std::int64_t>(p.ghosts()), in_place,
                                     through_channels};
  comm_.sum(std::span<std::int64_t>(counts));
  const auto [owned, ghost_count, in_place_count, channel_count] = counts;
  auto share = [](std::int64_t part, std::int64_t whole) {
    return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : 0.0;
  };
  stats_.ghost_fraction = share(ghost_count, owned);
  stats_.in_place_fraction = share(in_place_count, ghost_count);
  stats_.channel_fraction = share(channel_count, ghost_count);
}

std::int64_t Halo::fit_channels(const ParticleStore& p) {
  if (!use_channels_) return 0;
  // Sized for the largest update (every every_step field), half as much again, so that the ghost layer's
  // growth between rebuilds seldom sets up new channels (a collective call over the node).
  const std::size_t per = packed_bytes(p, Carry::ghost_update(FieldSet::all()));
  const auto nr = static_cast<std::size_t>(comm_.size());
  std::vector<std::size_t> need(nr);
  for (std::size_t r = 0; r < nr; ++r) need[r] = send_[r].size() * per;
  if (comm_.any(!channels_.fit(need))) {
    update_.wait();  // nothing in flight through the channels about to go
    for (auto& b : need) b += b / 2;
    channels_ = NodeChannels(comm_, need);
  }
  std::int64_t ghosts = 0;  // here, updated through a channel
  for (std::size_t r = 0; r < nr; ++r)
    if (channels_.carries_from(static_cast<int>(r), recv_[r].size() * per))
      ghosts += static_cast<std::int64_t>(recv_[r].size());
  return ghosts;
}

void Halo::update_ghosts(ParticleStore& p) {
  start_ghost_update(p, Carry::ghost_update(FieldSet::all()));
  finish_ghost_update(p);
}

void Halo::start_ghost_update(ParticleStore& p, Carry what) {
  if (!active()) return;
  if (update_started_) throw std::logic_error("Halo::start_ghost_update: the last update is not finished");
  if (what.kind != Carry::Kind::ghost_update)
    throw std::logic_error("Halo::start_ghost_update: a ghost update carries every_step fields only");
  update_carry_ = what;
  update_.wait();  // the last update's sends, whose buffers are packed again
  const auto nr = static_cast<std::size_t>(comm_.size());
  update_send_.resize(nr);
  update_recv_.resize(nr);
  update_send_segments_.resize(nr);
  update_recv_segments_.resize(nr);
  const std::size_t per = packed_bytes(p, what);
  // Both sides cut a message into the same segments, one a field.
  for (std::size_t r = 0; r < nr; ++r) {
    pack_fields(p, send_[r], what, update_send_[r]);
    packed_segments(p, what, send_[r].size(), static_cast<const std::byte*>(update_send_[r].data()),
                    update_send_segments_[r]);
    if (r < in_place_.size() && in_place_[r] != 0) {
      field_segments(p, what, recv_[r].front(), recv_[r].size(), update_recv_segments_[r]);
    } else {
      update_recv_[r].resize(recv_[r].size() * per);
      packed_segments(p, what, recv_[r].size(), update_recv_[r].data(), update_recv_segments_[r]);
    }
  }
  update_ = comm_.start_exchange(update_send_segments_, update_recv_segments_, use_channels_ ? &channels_ : nullptr);
  update_started_ = true;
}

bool Halo::ghosts_arrived() { return !update_started_ || update_.arrived(); }

void Halo::finish_ghost_update(ParticleStore& p) {
  if (!update_started_) return;
  update_.wait_arrived();
  update_started_ = false;
  const auto nr = static_cast<std::size_t>(comm_.size());
  for (std::size_t r = 0; r < nr; ++r)
    if (r >= in_place_.size() || in_place_[r] == 0) unpack_fields(p, recv_[r], update_carry_, update_recv_[r]);
}

}  // namespace sable
