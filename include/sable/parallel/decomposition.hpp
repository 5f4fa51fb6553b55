// Which rank owns which part of space. The global cell grid is grouped into coarse blocks of
// cells; METIS partitions the graph of blocks (vertex weight: the work in a block, particles plus
// contacts; edge weight: the cell faces two blocks share times the work per cell on both sides,
// a proxy for the ghosts a cut there makes); METIS stops once the parts are within its 3 %
// tolerance.
// Every rank holds the same block → rank map, computed on rank 0 and broadcast.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sable/neighbor/cell_grid.hpp"
#include "sable/parallel/comm.hpp"

namespace sable {

// The blocks' edge in cells for a grid of `cells` cells on `ranks` ranks: at least
// kBlocksPerRank blocks a rank (the granularity of the balance: a block's work is then a few per
// cent of a rank's), and at least kLeastBlocks in all, so that on few ranks the cut between two
// regions can follow a plane to within a cell or two instead of a coarse block's face. On 2 ranks,
// 32 400 beads (70 000 cells): blocks of 10 cells gave 5.8 % ghosts and an imbalance of 1.023,
// blocks of 2 cells 4.8 % and 1.008 (docs/performance.md, session 14). METIS then partitions ~10⁴
// vertices, a few milliseconds at a repartition.
inline constexpr double kBlocksPerRank = 32.0;
inline constexpr double kLeastBlocks = 8192.0;
int partition_block_edge(std::int64_t cells, int ranks);

class Decomposition {
 public:
  Decomposition() = default;
  // Blocks of `block_edge` cells per side; 0 chooses partition_block_edge.
  Decomposition(const CellGrid& grid, int ranks, int block_edge = 0);

  std::size_t blocks() const { return owner_.size(); }
  int block_edge() const { return edge_; }
  std::array<int, 3> block_dims() const { return bdims_; }
  int block_of_cell(int cell) const;
  int owner_of_block(std::size_t b) const { return owner_[b]; }
  int owner_of_cell(int cell) const { return owner_[static_cast<std::size_t>(block_of_cell(cell))]; }
  bool partitioned() const { return partitioned_; }
  const std::vector<int>& owners() const { return owner_; }

  // Partitions the blocks for the given work per block (the same vector on every rank), rank r
  // getting the fraction shares[r] of the work (equal shares when empty; the same on every rank).
  void partition(const std::vector<std::int64_t>& block_work, const Comm& comm, std::span<const double> shares = {});
  // Largest over the ranks of a rank's work over its share of the total (1 is perfect balance).
  double imbalance(const std::vector<std::int64_t>& block_work) const;
  // Each rank's fraction of the work at the last partition (equal until one is asked for).
  const std::vector<double>& shares() const { return shares_; }

 private:
  std::array<int, 3> cdims_{1, 1, 1};  // cells
  std::array<int, 3> bdims_{1, 1, 1};  // blocks
  int edge_ = 1;
  int ranks_ = 1;
  std::vector<int> owner_;
  std::vector<double> shares_{1.0};  // one per rank, summing to 1
  bool partitioned_ = false;
};

// Rank of every block by METIS k-way partitioning of the block graph (serial METIS, fixed seed:
// the same input gives the same map); part r gets the fraction shares[r] of the work (METIS'
// target partition weights; equal when empty).
std::vector<int> partition_blocks(const std::array<int, 3>& block_dims, const std::array<int, 3>& cell_dims,
                                  int block_edge, const std::vector<std::int64_t>& block_work, int parts,
                                  std::span<const double> shares = {});
// Shares made valid: one per part, each positive, summing to 1 (equal when empty).
std::vector<double> normalized_shares(std::span<const double> shares, int parts);

}  // namespace sable
