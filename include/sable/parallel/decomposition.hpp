// Which rank owns which part of space. The global cell grid is grouped into coarse blocks of
// cells; METIS partitions the graph of blocks (vertex weight: the work in a block, particles plus
// contacts; edge weight: the cell faces two blocks share, a proxy for the ghosts between them).
// Every rank holds the same block → rank map, computed on rank 0 and broadcast.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "sable/neighbor/cell_grid.hpp"
#include "sable/parallel/comm.hpp"

namespace sable {

class Decomposition {
 public:
  Decomposition() = default;
  // Blocks of `block_edge` cells per side; 0 chooses about 32 blocks per rank.
  Decomposition(const CellGrid& grid, int ranks, int block_edge = 0);

  std::size_t blocks() const { return owner_.size(); }
  int block_edge() const { return edge_; }
  std::array<int, 3> block_dims() const { return bdims_; }
  int block_of_cell(int cell) const;
  int owner_of_block(std::size_t b) const { return owner_[b]; }
  int owner_of_cell(int cell) const { return owner_[static_cast<std::size_t>(block_of_cell(cell))]; }
  bool partitioned() const { return partitioned_; }
  const std::vector<int>& owners() const { return owner_; }

  // Partitions the blocks for the given work per block (the same vector on every rank).
  void partition(const std::vector<std::int64_t>& block_work, const Comm& comm);
  // Largest work of a rank over the mean work (1 is perfect balance).
  double imbalance(const std::vector<std::int64_t>& block_work) const;

 private:
  std::array<int, 3> cdims_{1, 1, 1};  // cells
  std::array<int, 3> bdims_{1, 1, 1};  // blocks
  int edge_ = 1;
  int ranks_ = 1;
  std::vector<int> owner_;
  bool partitioned_ = false;
};

// Rank of every block by METIS k-way partitioning of the block graph (serial METIS, fixed seed:
// the same input gives the same map).
std::vector<int> partition_blocks(const std::array<int, 3>& block_dims, const std::array<int, 3>& cell_dims,
                                  int block_edge, const std::vector<std::int64_t>& block_work, int parts);

}  // namespace sable
