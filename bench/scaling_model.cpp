// Predicted strong and weak scaling beyond this machine (docs/scaling.md). Two parts:
//
// 1. Measured here, under `mpirun -np 2`: the cost of a grain-step (the force loop, integration,
//    guard and list upkeep: everything but the exchange) and the cost of a ghost per step (the
//    exchange phase over the ghosts a rank holds), from the phase timers of a run of the tiled
//    beads packing on two ranks.
// 2. Computed with the real partitioner (Decomposition's blocks of cells, METIS k-way with the
//    seed a run uses) for P = 2 … 4096 ranks and N = 1e6 … 1e9 grains of the study's beads
//    (d = 3 mm, solid fraction 0.6) in a cube: the work of every rank and the ghosts it receives —
//    the one-cell layer around each of its blocks that other ranks own, faces, edges and corners,
//    as the halo builds it — and the ranks it exchanges with. A step then takes
//      t = max over ranks of (W_r c_grain + G_r c_ghost + 2 M_r latency) + R allreduce(P),
//    R the step's reductions over the ranks: 1 (the guard's, which also carries the walls'
//    resultants of a scene without load control: sim/deferred_wall_sum.hpp) or 2 (a wall under
//    load control, whose resultants are summed at once).
//
// Usage: mpirun -np 2 build/release/bench/sable_bench_scaling_model [--csv build/scaling_model.csv]
//        [--latency 2e-6] [--reductions 1] [--tiles 5x6] [--steps 200] [--max-ranks 4096]
#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "beads_case.hpp"
#include "sable/parallel/comm.hpp"
#include "sable/parallel/decomposition.hpp"
#include "sable/sim/simulation.hpp"
#include "sable/sim/time_step.hpp"

namespace {

using namespace sable;

struct Costs {
  double grain = 0.0;  // s per owned grain per step
  double ghost = 0.0;  // s per ghost per step
  double ghost_fraction = 0.0;
};

// The tiled beads packing of bench/peers.py on the ranks of the world, sheared by its floor.
Costs measure_costs(const std::string& cache, int nx, int ny, int steps) {
  System sys = bench::beads_system(bench::beads_packing(cache), nx, ny, "hertz");
  Simulation sim(std::move(sys), 3e-4);
  sim.setup();
  for (int s = 0; s < steps / 10; ++s) sim.step();
  const PhaseTimer before = sim.timer();
  for (int s = 0; s < steps; ++s) sim.step();
  const PhaseTimer spent = sim.timer().since(before);
  double compute = 0.0;
  for (const Phase ph : {Phase::integrate, Phase::guard, Phase::neighbor, Phase::contact_forces})
    compute += spent.seconds(ph);
  const double exchange = spent.seconds(Phase::exchange);
  const Comm& comm = sim.system().comm;
  const auto& ps = sim.system().particles;
  // The slowest rank sets the pace: costs from the largest times over the ranks.
  Costs c;
  c.grain = comm.max(compute / (static_cast<double>(ps.owned()) * steps));
  c.ghost = comm.max(ps.ghosts() > 0 ? exchange / (static_cast<double>(ps.ghosts()) * steps) : 0.0);
  c.ghost_fraction = sim.halo().stats().ghost_fraction;
  return c;
}

struct Prediction {
  double imbalance = 1.0, ghost_fraction = 0.0, max_neighbors = 0.0, step_seconds = 0.0;
};

// The blocks of a decomposition of N grains on P ranks, partitioned by METIS, and what a step costs.
Prediction predict(double grains, int ranks, const Costs& c, double latency, int reductions) {
  const double d = 3e-3, skin = 3e-4, phi = 0.6;
  const double volume = grains * (std::numbers::pi / 6.0) * d * d * d / phi;
  const double cell = d + skin;  // reach: the largest grain's diameter plus the skin
  const double cells_per_side = std::max(1.0, std::floor(std::cbrt(volume) / cell));
  const double grains_per_cell = grains / (cells_per_side * cells_per_side * cells_per_side);
  // The blocks a run chooses (Decomposition).
  const int cd_side = static_cast<int>(cells_per_side);
  const int edge = partition_block_edge(static_cast<std::int64_t>(cd_side) * cd_side * cd_side, ranks);
  const int nb = (cd_side + edge - 1) / edge;
  const std::array<int, 3> bd{nb, nb, nb};
  const std::array<int, 3> cd{cd_side, cd_side, cd_side};
  auto extent = [&](int b) { return std::min(edge, cd_side - b * edge); };
  const std::size_t n_blocks = static_cast<std::size_t>(nb) * nb * nb;
  std::vector<std::int64_t> work(n_blocks);
  for (int z = 0; z < nb; ++z)
    for (int y = 0; y < nb; ++y)
      for (int x = 0; x < nb; ++x)
        work[static_cast<std::size_t>(x + nb * (y + nb * z))] =
            std::llround(grains_per_cell * extent(x) * extent(y) * extent(z));
  const std::vector<int> owner = partition_blocks(bd, cd, edge, work, ranks);
  std::vector<double> w(static_cast<std::size_t>(ranks), 0.0), g(static_cast<std::size_t>(ranks), 0.0);
  std::vector<std::set<int>> partners(static_cast<std::size_t>(ranks));
  // A rank's work from its blocks' cells (the integer weights METIS gets are rounded: with blocks
  // of a cell or two that rounding alone would make an imbalance).
  for (int z = 0; z < nb; ++z)
    for (int y = 0; y < nb; ++y)
      for (int x = 0; x < nb; ++x)
        w[static_cast<std::size_t>(owner[static_cast<std::size_t>(x + nb * (y + nb * z))])] +=
            grains_per_cell * extent(x) * extent(y) * extent(z);
  // What the halo sends: each cell of a block X (rank q) goes to every other rank r owning a cell
  // next to it. Along one axis a cell of X is next to the neighbour block on the low side if it
  // is X's first cell, on the high side if its last; so X's cells fall into at most 3 × 3 × 3
  // classes (first, last, between; first and last at once if X is one cell thick), and a class is
  // sent to r if any of the 26 neighbours it touches is r's: each ghost counted once per rank.
  struct AxisClass {
    bool low, high;
    int cells;
  };
  for (int z = 0; z < nb; ++z)
    for (int y = 0; y < nb; ++y)
      for (int x = 0; x < nb; ++x) {
        const int q = owner[static_cast<std::size_t>(x + nb * (y + nb * z))];
        std::array<int, 27> next{};  // owner of the neighbour at offset (dx, dy, dz), -1 outside
        std::vector<int> others;
        for (int k = 0; k < 27; ++k) {
          const int X = x + k % 3 - 1, Y = y + (k / 3) % 3 - 1, Z = z + k / 9 - 1;
          const bool in = X >= 0 && Y >= 0 && Z >= 0 && X < nb && Y < nb && Z < nb;
          next[static_cast<std::size_t>(k)] = in ? owner[static_cast<std::size_t>(X + nb * (Y + nb * Z))] : -1;
          const int r = next[static_cast<std::size_t>(k)];
          if (r >= 0 && r != q && std::find(others.begin(), others.end(), r) == others.end()) others.push_back(r);
        }
        if (others.empty()) continue;
        std::array<std::vector<AxisClass>, 3> classes;
        const int e[3] = {extent(x), extent(y), extent(z)};
        for (int a = 0; a < 3; ++a) {
          if (e[a] == 1) classes[a] = {{true, true, 1}};
          else classes[a] = {{true, false, 1}, {false, true, 1}, {false, false, e[a] - 2}};
        }
        auto touches = [](const AxisClass& c, int d) { return d == 0 || (d < 0 && c.low) || (d > 0 && c.high); };
        for (const int r : others) {
          double cells = 0.0;
          for (const auto& cx : classes[0])
            for (const auto& cy : classes[1])
              for (const auto& cz : classes[2]) {
                if (cx.cells * cy.cells * cz.cells == 0) continue;
                bool sent = false;
                for (int k = 0; k < 27 && !sent; ++k)
                  sent = next[static_cast<std::size_t>(k)] == r && touches(cx, k % 3 - 1) && touches(cy, (k / 3) % 3 - 1) &&
                         touches(cz, k / 9 - 1);
                if (sent) cells += static_cast<double>(cx.cells) * cy.cells * cz.cells;
              }
          g[static_cast<std::size_t>(r)] += cells * grains_per_cell;
          partners[static_cast<std::size_t>(r)].insert(q);
        }
      }
  Prediction p;
  const double mean = grains / ranks;
  double slowest = 0.0, ghosts = 0.0;
  for (int r = 0; r < ranks; ++r) {
    const auto k = static_cast<std::size_t>(r);
    p.max_neighbors = std::max(p.max_neighbors, static_cast<double>(partners[k].size()));
    ghosts += g[k];
    // Two messages per partner and step (ghost positions out and in).
    slowest = std::max(slowest, w[k] * c.grain + g[k] * c.ghost + 2.0 * static_cast<double>(partners[k].size()) * latency);
  }
  p.imbalance = *std::max_element(w.begin(), w.end()) / mean;
  p.ghost_fraction = ghosts / grains;
  // The step's reductions (the guard's flags, with or followed by the walls' exact resultants):
  // trees of log2(P) latencies each.
  p.step_seconds = slowest + reductions * std::log2(static_cast<double>(ranks)) * latency;
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  sable::MpiSession mpi(&argc, &argv);
  const Comm world = Comm::world();
  std::string csv = "build/scaling_model.csv", cache = "build/bench-cache";
  double latency = 2e-6;  // s per message on a cluster interconnect (InfiniBand: 1–2 µs; assumption, docs/scaling.md)
  int nx = 5, ny = 6, steps = 200, max_ranks = 4096, reductions = 1;
  const char* usage =
      "usage: mpirun -np 2 %s [--csv FILE] [--cache DIR] [--latency S] [--reductions 1|2] [--tiles NXxNY] [--steps N] "
      "[--max-ranks P]\n";
  // A flag's value as a number (an integer if asked) within [lo, hi]: a clear message and exit
  // code 2 otherwise, on every rank alike.
  auto number = [&](const std::string& flag, const std::string& text, double lo, double hi, bool integer) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(v >= lo && v <= hi) || (integer && v != std::floor(v))) {
      char range[96];
      std::snprintf(range, sizeof range, "%s in [%g, %g]", integer ? "an integer" : "a number", lo, hi);
      throw std::invalid_argument(flag + ": " + range + " expected, got '" + text + "'");
    }
    return v;
  };
  try {
    for (int k = 1; k < argc; k += 2) {
      const std::string a = argv[k];
      if (k + 1 >= argc) throw std::invalid_argument(a + ": a value expected");
      const std::string v = argv[k + 1];
      if (a == "--csv") csv = v;
      else if (a == "--cache") cache = v;
      else if (a == "--latency") latency = number(a, v, 0.0, 1.0, false);
      else if (a == "--reductions") reductions = static_cast<int>(number(a, v, 1, 2, true));
      else if (a == "--steps") steps = static_cast<int>(number(a, v, 1, 1e6, true));
      else if (a == "--max-ranks") max_ranks = static_cast<int>(number(a, v, 2, 1 << 20, true));
      else if (a == "--tiles") {
        char x = 0;
        if (std::sscanf(v.c_str(), "%d%c%d", &nx, &x, &ny) != 3 || x != 'x' || nx < 1 || ny < 1)
          throw std::invalid_argument("--tiles: NXxNY with NX, NY >= 1 expected, got '" + v + "'");
      } else {
        throw std::invalid_argument("unknown flag '" + a + "'");
      }
    }
  } catch (const std::invalid_argument& e) {
    if (world.root()) {
      std::fprintf(stderr, "sable_bench_scaling_model: %s\n", e.what());
      std::fprintf(stderr, usage, argv[0]);
    }
    return 2;
  }
  omp_set_num_threads(1);
  const Costs c = measure_costs(cache, nx, ny, steps);
  if (!world.root()) return 0;
  std::printf("measured on %d rank(s), %d grains: %.3g s per grain-step, %.3g s per ghost-step (ghost fraction %.3f)\n",
              world.size(), nx * ny * 3600, c.grain, c.ghost, c.ghost_fraction);
  std::printf("assumed: %.3g s per message (--latency), %d reductions a step (--reductions)\n\n", latency, reductions);
  std::ofstream out(csv);
  out << "kind,grains,ranks,imbalance,ghost_fraction,max_neighbor_ranks,step_seconds,efficiency\n";
  std::printf("%-6s %8s %6s %10s %8s %9s %12s %10s\n", "kind", "grains", "ranks", "imbalance", "ghosts", "partners",
              "step [s]", "efficiency");
  for (const double n : {1e6, 1e8, 1e9}) {
    const double t1 = n * c.grain;
    for (int p = 2; p <= max_ranks; p *= 2) {
      if (n / p < 200) break;  // fewer grains than a block's worth per rank
      const Prediction pr = predict(n, p, c, latency, reductions);
      const double eff = t1 / (p * pr.step_seconds);
      std::printf("%-6s %8.0e %6d %10.3f %8.3f %9.0f %12.4g %10.3f\n", "strong", n, p, pr.imbalance, pr.ghost_fraction,
                  pr.max_neighbors, pr.step_seconds, eff);
      out << "strong," << n << "," << p << "," << pr.imbalance << "," << pr.ghost_fraction << "," << pr.max_neighbors
          << "," << pr.step_seconds << "," << eff << "\n";
    }
  }
  for (const double per_rank : {1e4, 1e5, 1e6}) {
    const double t1 = per_rank * c.grain;
    for (int p = 2; p <= max_ranks; p *= 2) {
      const double n = per_rank * p;
      if (n > 1.01e9) break;
      const Prediction pr = predict(n, p, c, latency, reductions);
      const double eff = t1 / pr.step_seconds;
      std::printf("%-6s %8.0e %6d %10.3f %8.3f %9.0f %12.4g %10.3f\n", "weak", n, p, pr.imbalance, pr.ghost_fraction,
                  pr.max_neighbors, pr.step_seconds, eff);
      out << "weak," << n << "," << p << "," << pr.imbalance << "," << pr.ghost_fraction << "," << pr.max_neighbors << ","
          << pr.step_seconds << "," << eff << "\n";
    }
  }
  std::printf("[scaling_model] %s\n", csv.c_str());
  return 0;
}
