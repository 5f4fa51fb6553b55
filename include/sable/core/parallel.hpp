// When a loop is worth threading. Below these sizes the fork/join cost of an OpenMP region
// exceeds the work, and on an oversubscribed machine spinning threads make it far worse; the
// results are the same bits either way (see docs/ARCHITECTURE.md, "Determinism").
#pragma once

#include <cstddef>

namespace sable {

inline constexpr std::size_t kParallelParticles = 2048;  // per-particle loops
inline constexpr std::size_t kParallelCells = 64;         // non-empty cells in a colored traversal

}  // namespace sable
