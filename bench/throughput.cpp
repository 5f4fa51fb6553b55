// Throughput of the force loop on dense, settled packings of the study's glass beads, in
// particle-steps per second (= grains × steps / wall time of the stepping loop), for CTC1 (Hertz)
// and CTC2 (linear), at each thread count asked for, plus the memory the data structures hold.
//
//   sable_bench_throughput [--steps S] [--large N] [--wide-tiles X,Y] [--threads 1,2]
//                          [--cases beads,poly,wide] [--cache DIR]
//
// "beads": 3600 beads (d = 2.9–3.1 mm, ρ = 2546 kg/m³, seed §2.2) poured into a 60 × 60 mm box;
// "poly": 100 000 polydisperse grains (d uniform in 2–4 mm) poured into a 200 × 200 mm box;
// "wide": a size ratio of 10, d = 0.4–4 mm uniform by mass (number density ∝ d⁻³, 70 % of the grains
// below 0.8 mm), 25 000 grains poured into a 40 × 40 mm box, then tiled X × Y times side by side
// (5 × 8 = 1 000 000 grains). Each is settled under gravity once (cached as CSV) and timed while
// the floor shears it along x at 0.01 m/s (the cases of docs/performance.md).
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sable/parallel/comm.hpp"
#include "sable/scene/particle_generation.hpp"
#include "sable/sim/measure.hpp"
#include "sable/sim/simulation.hpp"
#include "sable/sim/time_step.hpp"

namespace {

using namespace sable;

const Material kGlass{"glass", 2546.0, 62e9, 0.25};   // seed Table 1
const Material kSteel{"steel", 7800.0, 200e9, 0.3};   // seed Table 1

// A box of Lx × Ly with a floor; linear stiffness k_n (N/m) and time step dt (s).
System make_system(const std::string& normal, const std::vector<PlacedSphere>& grains, double Lx, double Ly,
                   double height, double stiffness = 1e6, double dt = 1e-6) {
  System sys;
  sys.materials = {kGlass, kSteel};
  std::vector<PairProperties> props;
  for (const auto& a : sys.materials)
    for (const auto& b : sys.materials) {
      PairProperties p = material_pair(a, b);
      p.friction = (&a == &b) ? 0.3 : 0.15;   // seed Table 1
      p.restitution = 0.5;
      p.normal_stiffness = stiffness;
      p.tangential_viscosity = 0.6 * stiffness;
      props.push_back(p);
    }
  props[0].friction = 0.3;
  props[3].friction = 0.3;
  sys.pair_properties = PairTable<PairProperties>(2, props);
  sys.law_names = {normal, "spring", "none"};
  sys.rebind_laws();
  sys.gravity = {0, 0, -9.81};
  sys.dt = dt;  // 1e-6 s: seed §2.2
  sys.domain_lo = {-0.002, -0.002, -0.002};
  sys.domain_hi = {Lx + 0.002, Ly + 0.002, height + 0.004};
  std::int64_t id = 0;
  for (const auto& g : grains) sys.particles.add(id++, 0, g.radius, kGlass.density, g.position);
  auto wall = [&](const std::string& name, const Vec3& point, const Vec3& normal) {
    Wall w;
    w.name = name;
    w.shape = Plane{point, normal};
    w.material = 1;
    sys.walls.push_back(w);
  };
  wall("floor", {0, 0, 0}, {0, 0, 1});
  wall("x0", {0, 0, 0}, {1, 0, 0});
  wall("x1", {Lx, 0, 0}, {-1, 0, 0});
  wall("y0", {0, 0, 0}, {0, 1, 0});
  wall("y1", {0, Ly, 0}, {0, -1, 0});
  return sys;
}

// A named packing: grains poured into a box of side `side` and settled; cached as CSV so that
// later runs time the same packing.
struct PackingSpec {
  std::string name;
  std::int64_t count;
  SizeDistribution sizes;  // m
  double side;             // m, square box
  double pour_height;      // m, height of the region the grains are generated in
  double pour_gravity;     // m/s², a strong gravity pours fast; the packing then settles at 1 g
  int pour_steps;    // under pour_gravity
  int settle_steps;  // gravity ramped down to 1 g over as many, then as many at 1 g
  double stiffness = 1e6;  // N/m, linear law (seed Table 1)
  double dt = 1e-6;        // s
  int tiles_x = 1, tiles_y = 1;  // the settled box repeated side by side
  int settle_substeps = 1;  // the pour and settle run at dt / settle_substeps (as many more steps)
};

// The packing repeated tx × ty times along x and y (seams where the tiles meet).
std::vector<PlacedSphere> tiled(const std::vector<PlacedSphere>& tile, double side, int tx, int ty) {
  std::vector<PlacedSphere> out;
  out.reserve(tile.size() * static_cast<std::size_t>(tx * ty));
  for (int a = 0; a < tx; ++a)
    for (int b = 0; b < ty; ++b)
      for (const auto& g : tile) out.push_back({g.position + Vec3{a * side, b * side, 0.0}, g.radius});
  return out;
}

std::vector<PlacedSphere> settled_packing(const PackingSpec& spec, const std::string& cache_dir) {
  const std::string path = cache_dir + "/" + spec.name + "_settled.csv";
  std::vector<PlacedSphere> out;
  if (std::ifstream in(path); in) {
    double x, y, z, r;
    while (in >> x >> y >> z >> r) out.push_back({{x, y, z}, r});
    if (static_cast<std::int64_t>(out.size()) == spec.count) return out;
    out.clear();
  }
  std::fprintf(stderr, "[bench] settling %lld grains once (cached in %s) ...\n", static_cast<long long>(spec.count),
               path.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  auto loose = generate_spheres(BoxRegion{{0, 0, 0}, {spec.side, spec.side, spec.pour_height}}, spec.sizes, spec.count,
                                1, 4000, "bench");
  const int sub = spec.settle_substeps;
  System sys = make_system("linear", loose, spec.side, spec.side, spec.pour_height, spec.stiffness, spec.dt / sub);
  sys.law_names.tangential = "regularized";
  sys.rebind_laws();
  sys.gravity = {0, 0, -spec.pour_gravity};
  Simulation sim(std::move(sys), 3e-4);
  sim.setup();
  // Pour under the strong gravity, then bring gravity down to 1 g slowly, so that the bed lets its
  // elastic energy go without launching grains, then settle at 1 g.
  for (int s = 0; s < spec.pour_steps * sub; ++s) sim.step();
  const int settle = spec.settle_steps * sub;  // the ramp's steps, then as many at 1 g
  for (int s = 0; s < settle; ++s) {
    const double g = spec.pour_gravity + (9.81 - spec.pour_gravity) * (s + 1) / settle;
    sim.system().gravity = {0, 0, -g};
    sim.step();
  }
  for (int s = 0; s < settle; ++s) sim.step();
  const auto m = measure(sim.system(), sim.neighbors());
  std::fprintf(stderr, "[bench] settled in %.0f s: kinetic energy %.3g J, coordination %.2f\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), m.energy.kinetic(),
               m.contacts.coordination());
  std::filesystem::create_directories(cache_dir);
  std::ofstream o(path);
  o.precision(17);
  const auto& p = sim.system().particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    o << p.position[i].x << " " << p.position[i].y << " " << p.position[i].z << " " << p.radius[i] << "\n";
    out.push_back({p.position[i], p.radius[i]});
  }
  return out;
}

template <class V>
double bytes(const V& v) {
  return static_cast<double>(v.capacity() * sizeof(typename V::value_type));
}

double memory_bytes(Simulation& sim) {
  double b = 0.0;
  sim.system().particles.for_each_field([&](const FieldInfo&, auto& f) { b += bytes(f); });
  const auto& nb = sim.neighbors();
  for (const PairList* l : {&nb.pairs(), &nb.walls()}) b += bytes(l->row_start) + bytes(l->partner) + bytes(l->history);
  b += bytes(nb.bins().cell_begin) + bytes(nb.bins().cell_end);
  b += bytes(nb.near().list().row_start) + bytes(nb.near().list().entry);
  return b;
}

struct Result {
  double pss;       // particle-steps/s
  double contacts;  // per grain
  double bytes_per_grain;
  std::string phases;  // share of the timed loop's time in each phase of the step
  double entries;      // pair-list entries per grain
  double near_entries; // of them in the near list at the end (neighbor/near_list.hpp)
  double near_share;   // of the timed steps, those whose forces used the near list
  double one_level;    // candidates per grain a grid sized by the largest grain would examine
  int write_span;      // cells a large grain reaches (1: one-size search)
  double rebuild_steps;  // one rebuild's time in steps of the timed loop
};

double secs_per_step_inverse(double secs, int steps) { return steps / secs; }

// Candidates per grain at a rebuild if the cells were sized by the largest grain (one level): the
// grains of the own cell and of the 13 half-stencil cells. What the span search avoids.
double one_level_candidates(const System& sys, double reach) {
  const auto& p = sys.particles;
  const double cell = 2.0 * largest_radius(p) + reach;
  const CellGrid g(sys.domain_lo, sys.domain_hi, cell, std::size_t{1} << 26);
  std::vector<std::uint32_t> count(g.cells(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) ++count[static_cast<std::size_t>(g.index(p.position[i]))];
  double total = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto c = g.coords(p.position[i]);
    total += 0.5 * (count[static_cast<std::size_t>(g.index(c[0], c[1], c[2]))] - 1);
    for (const auto& o : kHalfStencil)
      if (g.contains(c[0] + o[0], c[1] + o[1], c[2] + o[2]))
        total += count[static_cast<std::size_t>(g.index(c[0] + o[0], c[1] + o[1], c[2] + o[2]))];
  }
  return total / static_cast<double>(p.size());
}

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;  // Linux: kilobytes
}

Result time_case(const std::string& normal, const std::vector<PlacedSphere>& grains, const PackingSpec& spec,
                 int steps, int threads) {
  omp_set_num_threads(threads);
  double top = 0.0;
  for (const auto& g : grains) top = std::max(top, g.position.z + g.radius);
  System sys = make_system(normal, grains, spec.side * spec.tiles_x, spec.side * spec.tiles_y, top, spec.stiffness,
                           spec.dt);
  // Hertz at the study's moduli: 0.6 of the Rayleigh step of the smallest grain (physics.md).
  if (normal == "hertz") sys.dt = std::min(spec.dt, 0.6 * time_step_report(sys).rayleigh);
  sys.walls[0].motion = VelocityProfile::constant({0.01, 0, 0});  // shear the packing
  Simulation sim(std::move(sys), 3e-4);
  sim.setup();
  for (int s = 0; s < steps / 10; ++s) sim.step();  // let the lists and caches warm up
  const PhaseTimer before = sim.timer();
  const std::int64_t near_before = sim.neighbors().near().near_evaluations();
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < steps; ++s) sim.step();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const PhaseTimer spent = sim.timer().since(before);
  std::string phases;
  for (int k = 0; k < static_cast<int>(Phase::count); ++k) {
    const auto ph = static_cast<Phase>(k);
    const double share = spent.seconds(ph) / secs;
    if (share < 0.0005) continue;
    char b[64];
    std::snprintf(b, sizeof b, "%s%s %.1f%%", phases.empty() ? "" : ", ", std::string(kPhaseNames[k]).c_str(), 100 * share);
    phases += b;
  }
  // What the stepping loop holds, before the rebuild below drops the near list.
  const double held = memory_bytes(sim);
  const auto near_entries = static_cast<double>(sim.neighbors().near().list().entry.size());
  const auto near_steps = static_cast<double>(sim.neighbors().near().near_evaluations() - near_before);
  // One whole rebuild (sort, binning, both lists, history carried over), timed on its own: a timed
  // window of a few hundred steps at rest holds none.
  const auto r0 = std::chrono::steady_clock::now();
  sim.neighbors().rebuild(sim.system());
  const double rebuild_secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
  const auto m = measure(sim.system(), sim.neighbors());
  const double n = static_cast<double>(sim.system().particles.size());
  const auto& range = sim.neighbors().range();
  return {n * steps / secs, m.contacts.coordination(), held / n, phases,
          static_cast<double>(sim.neighbors().pairs().entries()) / n, near_entries / n, near_steps / steps,
          one_level_candidates(sim.system(), range.reach),
          range.write_span(), rebuild_secs * secs_per_step_inverse(secs, steps)};
}

int run(int argc, char** argv) {
  std::int64_t large = 100000;
  int steps = 2000;
  std::vector<int> threads = {1, 2};
  std::string cache = "build/bench-cache";
  std::string cases = "beads,poly";
  int wide_x = 1, wide_y = 1;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--large") large = std::stoll(next());
    else if (a == "--steps") steps = std::stoi(next());
    else if (a == "--cache") cache = next();
    else if (a == "--cases") cases = next();
    else if (a == "--wide-tiles") {
      const std::string t = next();
      if (std::sscanf(t.c_str(), "%d,%d", &wide_x, &wide_y) != 2 || wide_x < 1 || wide_y < 1) {
        std::fprintf(stderr, "bench: --wide-tiles takes X,Y (each ≥ 1), not '%s'\n", t.c_str());
        return 2;
      }
    }
    else if (a == "--threads") {
      threads.clear();
      std::stringstream ss(next());
      for (std::string t; std::getline(ss, t, ',');) threads.push_back(std::stoi(t));
    } else {
      std::fprintf(stderr,
                   "usage: %s [--steps S] [--large N] [--wide-tiles X,Y] [--threads 1,2] [--cases beads,poly,wide] "
                   "[--cache DIR]\n",
                   argv[0]);
      return 2;
    }
  }
  // The box side keeps the poured height near 140 mm whatever the count: E[d³] = 30 mm³ for d in 2–4 mm.
  const double poly_side = std::sqrt(static_cast<double>(large) * 3.1416 / 6.0 * 30e-9 / 0.3 / 0.14);
  const std::vector<PackingSpec> specs = {
      {"beads", 3600, {2.9e-3, 3.1e-3}, 0.060, 0.075, 9.81 * 20, 60000, 30000},
      {"poly" + std::to_string(large), large, {2.0e-3, 4.0e-3}, poly_side, 0.14, 9.81 * 100, 30000, 15000},
      // Softer springs (k_n = 2e4 N/m) keep dt = 1e-6 s stable for the 0.4 mm grains (m = 8.5e-8 kg)
      // of the settled bed. The pour at 100 g, half a millimetre of overlap under a falling 4 mm
      // grain, launches small grains at 20 m/s, past the guard's 0.1 R a step at 1e-6 s (session 12,
      // with either friction law): it runs at half the step.
      {"wide", 25000, {0.4e-3, 4.0e-3, SizeDistribution::Weighting::mass}, 0.040, 0.060, 9.81 * 100, 15000, 10000,
       2e4, 1e-6, wide_x, wide_y, 2}};
  std::printf("%-12s %-7s %8s %7s %16s %10s %12s\n", "case", "law", "grains", "threads", "particle-steps/s",
              "contacts/g", "bytes/grain");
  for (const auto& spec : specs) {
    if (cases.find(spec.name.substr(0, 4)) == std::string::npos) continue;
    const auto grains = tiled(settled_packing(spec, cache), spec.side, spec.tiles_x, spec.tiles_y);
    const auto count = static_cast<std::int64_t>(grains.size());
    const int n_steps = count > 10000 ? std::max(100, static_cast<int>(steps * 3600 / count * 5)) : steps;
    const std::string name = spec.name == "wide" ? "wide" + std::to_string(grains.size()) : spec.name;
    for (const char* law : {"linear", "hertz"}) {
      if (spec.name == "wide" && std::string(law) == "hertz") continue;  // its Rayleigh step at 0.4 mm: 3e-8 s
      double base = 0.0;
      for (int th : threads) {
        const Result r = time_case(law, grains, spec, n_steps, th);
        if (th == threads.front()) base = r.pss;
        std::printf("%-12s %-7s %8zu %7d %16.4g %10.2f %12.0f   speed-up %.2f   [%s]   list %.1f/grain (near %.1f, %.0f%% of the steps), one-level "
                    "grid %.0f candidates/grain, span %d, a rebuild = %.1f steps, peak RSS %.0f B/grain\n",
                    name.c_str(), law, grains.size(), th, r.pss, r.contacts, r.bytes_per_grain, r.pss / base,
                    r.phases.c_str(), r.entries, r.near_entries, 100 * r.near_share, r.one_level, r.write_span, r.rebuild_steps,
                    peak_rss_bytes() / static_cast<double>(grains.size()));
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sable::MpiSession mpi(&argc, &argv);
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // a diverged settle or timed run: say so, no core dump
    std::fprintf(stderr, "bench: %s\n", e.what());
    return 1;
  }
}
