#include "sable/parallel/balance_polish.hpp"

#include <algorithm>
#include <numeric>

namespace sable {

namespace {

// A move of one block to a neighbouring part, and how it ranks against another.
struct Move {
  std::size_t block = 0;
  int to = -1;
  int gain = 0;             // faces on the receiving part minus faces on its own
  double load_after = 0.0;  // the receiving part's load over its target, after the move
  bool better_than(const Move& o) const {
    if (o.to < 0) return true;
    if (gain != o.gain) return gain > o.gain;
    if (load_after != o.load_after) return load_after < o.load_after;
    return block < o.block;
  }
};

}  // namespace

std::vector<int> polish_balance(const std::array<int, 3>& bd, std::span<const std::int64_t> work,
                                std::span<const double> shares, std::vector<int> part) {
  const auto parts = static_cast<int>(shares.size());
  const std::size_t nb = part.size();
  if (parts <= 1 || nb != work.size()) return part;
  std::vector<double> load(static_cast<std::size_t>(parts), 0.0);
  std::vector<std::vector<std::size_t>> blocks_of(static_cast<std::size_t>(parts));
  double total = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    const auto r = static_cast<std::size_t>(part[b]);
    load[r] += static_cast<double>(work[b]);
    total += static_cast<double>(work[b]);
    if (work[b] > 0) blocks_of[r].push_back(b);
  }
  if (total <= 0.0) return part;
  std::vector<double> target(static_cast<std::size_t>(parts));
  for (std::size_t r = 0; r < target.size(); ++r) target[r] = shares[r] * total;
  auto relative = [&](int r) { return load[static_cast<std::size_t>(r)] / target[static_cast<std::size_t>(r)]; };

  // The best move out of part r that lowers the larger of the two loads, if any.
  auto best_move = [&](int r) {
    Move best;
    const double now = relative(r);
    for (const std::size_t b : blocks_of[static_cast<std::size_t>(r)]) {
      const int x = static_cast<int>(b % static_cast<std::size_t>(bd[0]));
      const int y = static_cast<int>((b / static_cast<std::size_t>(bd[0])) % static_cast<std::size_t>(bd[1]));
      const int z = static_cast<int>(b / (static_cast<std::size_t>(bd[0]) * static_cast<std::size_t>(bd[1])));
      const int c[3] = {x, y, z};
      int own = 0;
      std::array<int, 6> other{}, faces{};
      int n_other = 0;
      for (int a = 0; a < 3; ++a)
        for (const int s : {-1, 1}) {
          int n[3] = {x, y, z};
          n[a] = c[a] + s;
          if (n[a] < 0 || n[a] >= bd[a]) continue;
          const int q = part[static_cast<std::size_t>(n[0] + bd[0] * (n[1] + bd[1] * n[2]))];
          if (q == r) {
            ++own;
            continue;
          }
          int k = 0;
          while (k < n_other && other[static_cast<std::size_t>(k)] != q) ++k;
          if (k == n_other) other[static_cast<std::size_t>(n_other++)] = q;
          ++faces[static_cast<std::size_t>(k)];
        }
      for (int k = 0; k < n_other; ++k) {
        const int q = other[static_cast<std::size_t>(k)];
        const double after = (load[static_cast<std::size_t>(q)] + static_cast<double>(work[b])) / target[static_cast<std::size_t>(q)];
        if (!(after < now)) continue;
        const Move m{b, q, faces[static_cast<std::size_t>(k)] - own, after};
        if (m.better_than(best)) best = m;
      }
    }
    return best;
  };

  // One block per overloaded part per round, the most overloaded first: each move is the best for
  // the cut given the ones before. (Letting a part make all its moves of a round at once, in the
  // round's first order, scattered bumps over the boundary: the settled layer's ghosts in
  // decomposition_test at 1.19 × a plane's, against 1.05 this way.) A round that moves nothing
  // ends the polish. The cap only bounds the time on pathological input: two parts of a fine grid
  // (65 536 blocks, 3 % apart) need ~1000 rounds, 0.4 s.
  constexpr int kMaxRounds = 1 << 14;
  std::vector<int> order(static_cast<std::size_t>(parts));
  for (int round = 0; round < kMaxRounds; ++round) {
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return relative(a) > relative(b); });
    bool moved = false;
    for (const int r : order) {
      if (relative(r) <= 1.0 + kPolishTolerance) continue;
      const Move m = best_move(r);
      if (m.to < 0) continue;
      auto& from = blocks_of[static_cast<std::size_t>(r)];
      from.erase(std::find(from.begin(), from.end(), m.block));
      auto& into = blocks_of[static_cast<std::size_t>(m.to)];
      into.insert(std::lower_bound(into.begin(), into.end(), m.block), m.block);
      load[static_cast<std::size_t>(r)] -= static_cast<double>(work[m.block]);
      load[static_cast<std::size_t>(m.to)] += static_cast<double>(work[m.block]);
      part[m.block] = m.to;
      moved = true;
    }
    if (!moved) break;
  }
  return part;
}

}  // namespace sable
