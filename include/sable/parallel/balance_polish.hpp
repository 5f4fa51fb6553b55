// The last few per cent of balance that METIS leaves. METIS balances a partition to within its
// tolerance (METIS_OPTION_UFACTOR: 1.03 for k-way by default, METIS 5.1 manual) and stops there, but ranks
// that meet every step go at the pace of the heaviest: on the weak beads case (7200 grains on 2
// ranks, blocks of one cell) its map left one rank at 1.010 times the mean work, a point of
// parallel efficiency lost at every step (docs/performance.md, session 22).
//
// polish_balance moves blocks across the boundaries, from parts above their share to lighter
// neighbouring parts, until every part is within kPolishTolerance of its share or no move helps.
// A move must lower the larger of the two parts' loads (relative to their shares), so the sorted
// loads fall at every move and the polish ends. Of an overloaded part's blocks, it moves the one
// with the most faces on the receiving part and the fewest on its own: the cut, a proxy for the
// ghosts, grows least (and shrinks where METIS left a bump).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace sable {

// Parts are left alone when their work is within this fraction above their share.
inline constexpr double kPolishTolerance = 1e-3;

// `part`: a block → part map (METIS') of the block grid `block_dims` (x fastest); `work`: each
// block's work; `shares`: each part's fraction of the total (normalized, one per part). Returns
// the polished map. Deterministic: the same input gives the same map. Blocks without work stay.
std::vector<int> polish_balance(const std::array<int, 3>& block_dims, std::span<const std::int64_t> work,
                                std::span<const double> shares, std::vector<int> part);

}  // namespace sable
