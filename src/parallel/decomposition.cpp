#include "sable/parallel/decomposition.hpp"

#include <metis.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sable/core/error.hpp"

namespace sable {

Decomposition::Decomposition(const CellGrid& grid, int ranks, int block_edge) : ranks_(std::max(1, ranks)) {
  cdims_ = grid.dims();
  edge_ = block_edge > 0 ? block_edge : partition_block_edge(static_cast<std::int64_t>(grid.cells()), ranks_);
  for (int a = 0; a < 3; ++a) bdims_[a] = (cdims_[a] + edge_ - 1) / edge_;
  owner_.assign(static_cast<std::size_t>(bdims_[0]) * bdims_[1] * bdims_[2], 0);
  shares_ = normalized_shares({}, ranks_);
  partitioned_ = ranks_ == 1;
}

std::vector<double> normalized_shares(std::span<const double> shares, int parts) {
  const auto n = static_cast<std::size_t>(std::max(1, parts));
  if (shares.size() != n) return std::vector<double>(n, 1.0 / static_cast<double>(n));
  double total = 0.0;
  for (const double s : shares) {
    if (!(s > 0.0) || !std::isfinite(s)) throw RunError("normalized_shares: every share must be positive and finite");
    total += s;
  }
  std::vector<double> out(shares.begin(), shares.end());
  for (double& s : out) s /= total;
  return out;
}

int partition_block_edge(std::int64_t cells, int ranks) {
  const double blocks = std::max(kBlocksPerRank * std::max(1, ranks), kLeastBlocks);
  return std::max(1, static_cast<int>(std::floor(std::cbrt(static_cast<double>(cells) / blocks))));
}

int Decomposition::block_of_cell(int cell) const {
  const int x = cell % cdims_[0], y = (cell / cdims_[0]) % cdims_[1], z = cell / (cdims_[0] * cdims_[1]);
  return x / edge_ + bdims_[0] * (y / edge_ + bdims_[1] * (z / edge_));
}

void Decomposition::partition(const std::vector<std::int64_t>& block_work, const Comm& comm,
                              std::span<const double> shares) {
  if (ranks_ == 1) return;
  shares_ = normalized_shares(shares, ranks_);
  std::vector<int> map;
  if (comm.root()) map = partition_blocks(bdims_, cdims_, edge_, block_work, ranks_, shares_);
  comm.broadcast(map, 0);
  owner_ = std::move(map);
  partitioned_ = true;
}

double Decomposition::imbalance(const std::vector<std::int64_t>& block_work) const {
  std::vector<double> work(static_cast<std::size_t>(ranks_), 0.0);
  double total = 0.0;
  for (std::size_t b = 0; b < owner_.size(); ++b) {
    work[static_cast<std::size_t>(owner_[b])] += static_cast<double>(block_work[b]);
    total += static_cast<double>(block_work[b]);
  }
  if (total <= 0.0) return 1.0;
  double worst = 0.0;
  for (std::size_t r = 0; r < work.size(); ++r) worst = std::max(worst, work[r] / (shares_[r] * total));
  return worst;
}

// METIS weight units per unit of block work (a grain or a contact); an empty block weighs one.
constexpr double kWorkUnits = 64.0;

std::vector<int> partition_blocks(const std::array<int, 3>& bd, const std::array<int, 3>& cd, int edge,
                                  const std::vector<std::int64_t>& block_work, int parts,
                                  std::span<const double> shares) {
  const std::size_t nb = static_cast<std::size_t>(bd[0]) * bd[1] * bd[2];
  if (block_work.size() != nb) throw RunError("partition_blocks: one work value per block expected");
  if (parts <= 1 || nb <= 1) return std::vector<int>(nb, 0);
  // Cells of a block along each axis (blocks at the far faces may be partial).
  auto extent = [&](int b, int a) { return std::min(edge, cd[a] - b * edge); };
  auto cells_of = [&](int x, int y, int z) { return static_cast<double>(extent(x, 0) * extent(y, 1) * extent(z, 2)); };
  std::vector<idx_t> xadj{0}, adjncy;
  std::vector<double> vertex, edge_cost;  // weights before METIS' integers
  xadj.reserve(nb + 1);
  for (int z = 0; z < bd[2]; ++z)
    for (int y = 0; y < bd[1]; ++y)
      for (int x = 0; x < bd[0]; ++x) {
        const std::size_t b = static_cast<std::size_t>(x + bd[0] * (y + bd[1] * z));
        // Empty blocks still weigh something, so that every rank gets a region, but little: at a
        // unit each, the empty cells above a settled packing (70 % of the 3600 beads' grid at
        // blocks of one cell) weighed a fifth of the total, and METIS balanced them against the
        // grains (two ranks at 1.76× the mean work; docs/performance.md).
        vertex.push_back(kWorkUnits * static_cast<double>(block_work[b]) + 1.0);
        const int c[3] = {x, y, z};
        for (int a = 0; a < 3; ++a)
          for (int s : {-1, 1}) {
            int n[3] = {x, y, z};
            n[a] += s;
            if (n[a] < 0 || n[a] >= bd[a]) continue;
            const std::size_t nbr = static_cast<std::size_t>(n[0] + bd[0] * (n[1] + bd[1] * n[2]));
            adjncy.push_back(static_cast<idx_t>(nbr));
            // The ghosts a cut here makes: the shared face's cells times the work per cell of the
            // two blocks (+1: never zero). Face area alone would make a cut through empty space
            // as costly as one through the grains, and METIS would trade one for the other.
            const int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
            const double face = static_cast<double>(extent(c[b1], b1) * extent(c[b2], b2));
            const double density = 0.5 * (static_cast<double>(block_work[b]) / cells_of(x, y, z) +
                                          static_cast<double>(block_work[nbr]) / cells_of(n[0], n[1], n[2]));
            edge_cost.push_back(1.0 + kWorkUnits * face * density);
          }
        xadj.push_back(static_cast<idx_t>(adjncy.size()));
      }
  // METIS adds the weights in its 32-bit idx_t (Debian's build): scaled so that each total stays
  // below 2^29 (a run of 1e9 grains has ~6e9 units of work), every weight at least 1.
  auto integers = [](const std::vector<double>& w) {
    double total = 0.0;
    for (const double v : w) total += v;
    const double scale = std::min(1.0, static_cast<double>(1 << 29) / std::max(total, 1.0));
    std::vector<idx_t> out(w.size());
    for (std::size_t k = 0; k < w.size(); ++k) out[k] = static_cast<idx_t>(std::max(1.0, std::round(w[k] * scale)));
    return out;
  };
  std::vector<idx_t> vwgt = integers(vertex), adjwgt = integers(edge_cost);
  idx_t nv = static_cast<idx_t>(nb), ncon = 1, np = parts, objval = 0;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 20261212;
  options[METIS_OPTION_CONTIG] = 0;
  std::vector<idx_t> part(nb, 0);
  // Target weights in METIS' real_t (float in Debian's build), summing to 1 as it checks.
  std::vector<real_t> targets;
  if (!shares.empty()) {
    const std::vector<double> f = normalized_shares(shares, parts);
    targets.assign(f.begin(), f.end());
    real_t sum = 0;
    for (std::size_t r = 0; r + 1 < targets.size(); ++r) sum += targets[r];
    targets.back() = static_cast<real_t>(1) - sum;
  }
  const int rc = METIS_PartGraphKway(&nv, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr, adjwgt.data(), &np,
                                     targets.empty() ? nullptr : targets.data(), nullptr, options, &objval, part.data());
  if (rc != METIS_OK) throw RunError("METIS_PartGraphKway failed with code " + std::to_string(rc));
  // METIS stops once every part is within its tolerance (3 %): a polish that took the parts to
  // within a block of their shares gained nothing measurable (docs/performance.md, "Tuning").
  return std::vector<int>(part.begin(), part.end());
}

}  // namespace sable
