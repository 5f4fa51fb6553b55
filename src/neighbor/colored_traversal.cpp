#include "sable/neighbor/colored_traversal.hpp"

#include <omp.h>
#include <sched.h>

#include <algorithm>
#include <stdexcept>

#include "sable/core/spin_wait.hpp"

namespace sable {

namespace {

// f(i) for the particles of a block's cells.
template <class F>
void for_each_grain(const CellBinning& bins, const CellBinning::Block& block, F&& f) {
  for (std::uint32_t ci = block.first; ci < block.last; ++ci) {
    const int c = bins.cells[ci];
    for (std::uint32_t i = bins.begin(c); i < bins.end(c); ++i) f(i);
  }
}

// The particles a block writes: those of its rows, f(i), and their partners, f(j).
template <class F>
void for_each_written(const CellBinning& bins, const PairList& pairs, const CellBinning::Block& block, F&& f) {
  for_each_grain(bins, block, [&](std::uint32_t i) {
    f(i);
    for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k) f(pairs.partner[k]);
  });
}

std::uint32_t first_particle(const CellBinning& bins, const CellBinning::Block& block, std::uint32_t particles) {
  std::uint32_t f = particles;
  for (std::uint32_t ci = block.first; ci < block.last; ++ci) f = std::min(f, bins.begin(bins.cells[ci]));
  return f;
}

// A grain's work: 1, and 1 for each of its pair and wall entries (what the kernels walk).
struct Work {
  const PairList& pairs;
  std::uint32_t wall_rows;
  const PairList& walls;
  std::uint64_t operator()(std::uint32_t i) const {
    std::uint64_t w = 1 + pairs.row_start[i + 1] - pairs.row_start[i];
    if (i < wall_rows) w += walls.row_start[i + 1] - walls.row_start[i];
    return w;
  }
};

// Edges splitting [0, particles) into runs of equal work. Each edge is the first particle of a
// block (`starts`, ascending), the one whose work before it is nearest the edge's aim: a block then
// lies in one share, and a thread's blocks carry its share's work. An edge inside a block gave the
// whole block to the lower thread, up to a block's work (~1.2 % of it on the weak 7200-grain case)
// more than its aim, on one side only.
void split_work(const Work& work, std::uint32_t particles, std::span<const std::uint32_t> starts, TraversalPlan& plan) {
  const auto nt = static_cast<std::size_t>(plan.threads);
  std::vector<std::uint64_t> before(static_cast<std::size_t>(particles) + 1, 0);  // work of [0, i)
  for (std::uint32_t i = 0; i < particles; ++i) before[i + 1] = before[i] + work(i);
  const auto total = static_cast<double>(before[particles]);
  plan.share_edge.assign(nt + 1, particles);
  plan.share_edge[0] = 0;
  for (std::size_t t = 1; t < nt; ++t) {
    const double aim = total * static_cast<double>(t) / static_cast<double>(nt);  // the work before edge t
    auto work_before = [&](std::uint32_t i) { return static_cast<double>(before[i]); };
    // The first start with at least the aim's work before it, and the start before that.
    const auto at = std::lower_bound(starts.begin(), starts.end(), aim,
                                     [&](std::uint32_t i, double a) { return work_before(i) < a; });
    std::uint32_t edge = at == starts.end() ? particles : *at;
    if (at != starts.begin() && aim - work_before(*(at - 1)) < work_before(edge) - aim) edge = *(at - 1);
    plan.share_edge[t] = std::max(edge, plan.share_edge[t - 1]);
  }
}

}  // namespace

TraversalPlan plan_traversal(const CellBinning& bins, const PairList& pairs, const PairList& walls,
                             std::uint32_t particles, int threads) {
  TraversalPlan plan;
  plan.particles = particles;
  plan.threads = std::max(threads, 1);
  plan.split = plan.threads > 1 && bins.cells.size() >= kParallelCells;
  if (!plan.split) return plan;
  const auto nt = static_cast<std::size_t>(plan.threads);
  const auto wall_rows = walls.row_start.empty() ? 0u : static_cast<std::uint32_t>(walls.row_start.size() - 1);
  const Work work{pairs, wall_rows, walls};
  std::array<std::vector<std::uint32_t>, kColors> first;  // per color, per block: its first particle
  std::vector<std::uint32_t> starts;                        // all of them, ascending
  for (int color = 0; color < kColors; ++color) {
    const auto& blocks = bins.blocks_of_color[static_cast<std::size_t>(color)];
    auto& f = first[static_cast<std::size_t>(color)];
    for (const auto& block : blocks) f.push_back(first_particle(bins, block, particles));
    starts.insert(starts.end(), f.begin(), f.end());
  }
  std::sort(starts.begin(), starts.end());
  split_work(work, particles, starts, plan);
  auto thread_of = [&plan](std::uint32_t i) {
    return static_cast<std::uint32_t>(std::upper_bound(plan.share_edge.begin(), plan.share_edge.end(), i) -
                                      plan.share_edge.begin() - 1);
  };
  // Which threads write each particle (the lowest and the highest): the one that zeroes it and
  // those whose blocks reach it. Shares follow the storage order, that is space, so the threads
  // near a particle have neighboring numbers and a range says as much as a set.
  std::vector<std::uint32_t> lowest(particles), highest(particles);
  for (std::uint32_t t = 0; t < nt; ++t)
    for (std::uint32_t i = plan.share_edge[t]; i < plan.share_edge[t + 1]; ++i) lowest[i] = highest[i] = t;
  std::array<std::vector<std::uint32_t>, kColors> runner;  // per color, per block: its thread
  for (int color = 0; color < kColors; ++color) {
    const auto& blocks = bins.blocks_of_color[static_cast<std::size_t>(color)];
    auto& r = runner[static_cast<std::size_t>(color)];
    r.resize(blocks.size());
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const std::uint32_t t = thread_of(std::min(first[static_cast<std::size_t>(color)][b], particles - 1));
      r[b] = t;
      for_each_written(bins, pairs, blocks[b], [&](std::uint32_t i) {
        lowest[i] = std::min(lowest[i], t);
        highest[i] = std::max(highest[i], t);
      });
    }
  }
  plan.shared.resize(particles);
  for (std::uint32_t i = 0; i < particles; ++i) plan.shared[i] = lowest[i] != highest[i] ? 1 : 0;
  plan.steps.assign(nt, {});
  plan.color_start.assign(nt, {});
  for (int color = 0; color < kColors; ++color) {
    const auto c = static_cast<std::size_t>(color);
    const auto& blocks = bins.blocks_of_color[c];
    for (std::uint32_t t = 0; t < nt; ++t) plan.color_start[t][c] = static_cast<std::uint32_t>(plan.steps[t].size());
    std::vector<std::vector<TraversalPlan::Step>> late(nt);  // each thread's boundary blocks
    for (std::uint32_t b = 0; b < blocks.size(); ++b) {
      const std::uint32_t t = runner[c][b];
      std::uint32_t lo = t, hi = t;
      for_each_written(bins, pairs, blocks[b], [&](std::uint32_t i) {
        lo = std::min(lo, lowest[i]);
        hi = std::max(hi, highest[i]);
      });
      const TraversalPlan::Step step{b, lo, lo == hi ? lo : hi + 1};
      (lo == hi ? plan.steps[t] : late[t]).push_back(step);
    }
    for (std::uint32_t t = 0; t < nt; ++t) plan.steps[t].insert(plan.steps[t].end(), late[t].begin(), late[t].end());
  }
  for (std::uint32_t t = 0; t < nt; ++t) plan.color_start[t][kColors] = static_cast<std::uint32_t>(plan.steps[t].size());
  return plan;
}

GhostWaits plan_ghost_waits(const CellBinning& bins, const PairList& pairs, std::uint32_t particles,
                            std::uint32_t first_ghost) {
  GhostWaits waits;
  // Per grain: the lowest color of a late block that writes it (kColors: none). Colors in
  // ascending order, so a block's late writers of lower colors are all known when it is decided.
  std::vector<std::uint8_t> late_from(particles, static_cast<std::uint8_t>(kColors));
  for (int color = 0; color < kColors; ++color) {
    const auto c = static_cast<std::size_t>(color);
    const auto& blocks = bins.blocks_of_color[c];
    waits.late[c].assign(blocks.size(), 0);
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      bool late = false;
      for_each_written(bins, pairs, blocks[b], [&](std::uint32_t i) { late = late || i >= first_ghost || late_from[i] < color; });
      if (!late) {
        ++waits.early_blocks;
        continue;
      }
      waits.late[c][b] = 1;
      ++waits.late_blocks;
      for_each_written(bins, pairs, blocks[b], [&](std::uint32_t i) {
        late_from[i] = std::min(late_from[i], static_cast<std::uint8_t>(color));
      });
    }
  }
  return waits;
}

TraversalPlan ghost_phase_plan(const TraversalPlan& plan, const GhostWaits& waits, bool late) {
  if (!plan.split) throw std::logic_error("ghost_phase_plan: a plan split over threads expected");
  TraversalPlan out = plan;
  out.every_block = false;
  const std::uint8_t want = late ? 1 : 0;
  for (std::size_t t = 0; t < plan.steps.size(); ++t) {
    auto& steps = out.steps[t];
    steps.clear();
    for (int color = 0; color < kColors; ++color) {
      const auto c = static_cast<std::size_t>(color);
      out.color_start[t][c] = static_cast<std::uint32_t>(steps.size());
      for (std::uint32_t s = plan.color_start[t][c]; s < plan.color_start[t][c + 1]; ++s)
        if (waits.late[c].at(plan.steps[t][s].block) == want) steps.push_back(plan.steps[t][s]);
    }
    out.color_start[t][kColors] = static_cast<std::uint32_t>(steps.size());
  }
  return out;
}

TraversalBoard::TraversalBoard(const TraversalPlan& plan)
    : threads_(static_cast<std::size_t>(plan.threads)), patience_(plan.patience) {}

int waiting_patience(int threads, int cpus, int places, bool bound) {
  const bool own_cores = bound ? places >= threads : cpus >= threads;
  return own_cores ? kOwnCorePatience : kSharedCorePatience;
}

int waiting_patience(int threads) {
  const bool bound = omp_get_proc_bind() != omp_proc_bind_false;
  int cpus = 1;
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (sched_getaffinity(0, sizeof mask, &mask) == 0) cpus = CPU_COUNT(&mask);
  return waiting_patience(threads, cpus, omp_get_num_places(), bound);
}

void TraversalBoard::wait_until_reached(std::size_t t, int progress) const {
  // The awaited thread is normally a block or two away; past the patience, give the core away.
  for (int spins = 0; !reached(t, progress);) spin_or_yield(spins, patience_);
}

}  // namespace sable
