// Hard numerical cases (docs/reliability.md): each asserts that the run stays stable and physical,
// not only that it does not crash. Any StepFailure (sim/step_guard.hpp) fails the test.
#include <gtest/gtest.h>

#include <set>
#include <utility>

#include <cmath>

#include "sable/core/random.hpp"
#include "sable/sim/measure.hpp"
#include "sable/sim/time_step.hpp"
#include "sable/sim/wetting.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

const double kR = 1.5e-3;  // the study's beads, 3 mm

// nx × ny × nz grains of radius r on a cubic lattice of pitch a from `origin`, jittered by up to
// `jitter` (m) per axis so that the packing is not a crystal.
void lattice(test::SystemBuilder& b, int nx, int ny, int nz, double r, double a, const Vec3& origin, double jitter,
             RandomStream& rng, int material = 0) {
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        b.grain(material, r,
                origin + Vec3{a * i + rng.uniform(-jitter, jitter), a * j + rng.uniform(-jitter, jitter), a * k});
}

// An open box [0, L]² × [0, ∞) of walls: floor and four sides.
void open_box(test::SystemBuilder& b, double L, double height, int material) {
  b.wall("floor", Plane{{0, 0, 0}, {0, 0, 1}}, material);
  b.wall("x0", Plane{{0, 0, 0}, {1, 0, 0}}, material).wall("x1", Plane{{L, 0, 0}, {-1, 0, 0}}, material);
  b.wall("y0", Plane{{0, 0, 0}, {0, 1, 0}}, material).wall("y1", Plane{{0, L, 0}, {0, -1, 0}}, material);
  b.sys.domain_lo = {-0.002, -0.002, -0.002};
  b.sys.domain_hi = {L + 0.002, L + 0.002, height};
  b.sys.gravity = {0, 0, -9.81};
}

bool all_finite(const ParticleStore& p) {
  for (std::size_t i = 0; i < p.owned(); ++i)
    for (const Vec3& v : {p.position[i], p.velocity[i], p.angular_velocity[i], p.force[i]})
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return false;
  return true;
}

TEST(HardCases, StudyEq7FrictionInADensePackingSettlesToRestWithSmallOverlaps) {
  // The seed's eq. 7 at its own K_t = 0.6e6 N s/m, K_n = 1e6 N/m and dt = 1e-6 s (§2.2, Table 1),
  // 6 layers of beads (each resting in the hollows of the one below) poured into a box: the
  // viscous branch is integrated implicitly and must neither chatter nor blow up with many
  // contacts per grain.
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", "regularized", "none");
  b.all_pairs([](PairProperties& p) {
    p.tangential_viscosity = 0.6e6;
    p.normal_stiffness = 1e6;
  });
  RandomStream rng(7);
  const double a = 2 * kR + 0.1e-3, L = 6 * a;
  for (int k = 0; k < 6; ++k) {
    const int n = k % 2 == 0 ? 6 : 5;
    const double shift = k % 2 == 0 ? 0.5 * a : a;
    lattice(b, n, n, 1, kR, a, {shift, shift, kR + 0.05e-3 + k * 0.75 * a}, 0.02e-3, rng);
  }
  open_box(b, L, 0.05, 1);
  Simulation sim(b.build(), 0.3e-3);
  sim.setup();
  const Measurement start = measure(sim.system(), sim.neighbors());
  double peak = 0.0;
  Measurement m;
  for (int s = 1; s <= static_cast<int>(0.03 / sim.system().dt); ++s) {
    sim.step();
    if (s % 500 == 0) {
      m = measure(sim.system(), sim.neighbors());
      peak = std::max(peak, m.energy.kinetic());
    }
  }
  ASSERT_TRUE(all_finite(sim.system().particles));
  // A packing, not a gas: grain–grain coordination 2.5–3.9 over the lattice's seeds 7–11 (a
  // small box, where a grain leans on the walls too: its rounding-level chaos picks one), ≪ 1 in a gas.
  EXPECT_GT(m.contacts.coordination(), 2.0);
  EXPECT_LT(m.energy.kinetic(), 1e-2 * peak) << "not at rest";
  EXPECT_LT(m.contacts.max_overlap_ratio, 0.01);
  // The energy books close to first order in dt (docs/reliability.md: 6.5 % of the released
  // potential at dt = 1e-6 s, halving with dt): a bound that catches a broken law, not round-off.
  const double released = start.energy.gravity_potential - m.energy.gravity_potential;
  EXPECT_GT(released, 0.0);
  EXPECT_LT(std::abs(m.energy.balance() - start.energy.balance()), 0.1 * released);
}

// Touching pairs (brute force over all grains) that the pair list lacks: the fine cells of the small
// grains must still let the large grain find all of them (neighbor/search_range.hpp).
long touching_pairs_missing_from_list(const Simulation& sim) {
  const auto& p = sim.system().particles;
  const PairList& list = sim.neighbors().pairs();
  std::set<std::pair<std::int64_t, std::int64_t>> listed;
  for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k)
      listed.insert(std::minmax(p.id[i], p.id[list.partner[k]]));
  long missing = 0;
  for (std::size_t i = 0; i < p.owned(); ++i)
    for (std::size_t j = i + 1; j < p.owned(); ++j) {
      const double cut = p.radius[i] + p.radius[j];
      if (norm2(p.position[i] - p.position[j]) < cut * cut && !listed.contains(std::minmax(p.id[i], p.id[j]))) ++missing;
    }
  return missing;
}

TEST(HardCases, PolydisperseOneToTwentyKeepsEveryGrainAndContactAndCreatesNoEnergy) {
  // A grain of R = 2 mm dropped onto a bed of 800 grains of R = 0.1 mm: mass ratio 8000, the time
  // step set by the small grains, the cells by the small grains too, the large grain searching
  // ten cells to each side (neighbor/search_range.hpp).
  const double big = 2e-3, small = 0.1e-3, L = 4.3e-3;
  test::SystemBuilder b({test::glass(), test::steel()}, "linear", "spring", "none");
  b.all_pairs([](PairProperties& p) {
    p.normal_stiffness = 1e4;
    p.restitution = 0.3;
  });
  RandomStream rng(11);
  lattice(b, 20, 20, 2, small, 0.21e-3, {0.155e-3, 0.155e-3, small + 0.005e-3}, 0.004e-3, rng);
  b.grain(0, big, {0.5 * L, 0.5 * L, 0.6e-3 + big});
  open_box(b, L, 0.03, 1);
  // Closed: the impact splashes small grains up.
  b.wall("lid", Plane{{0, 0, 0.008}, {0, 0, -1}}, 1);
  System sys = b.build();
  sys.dt = 0.5 * time_step_report(sys).stable_limit;
  Simulation sim(std::move(sys), 0.02e-3);
  sim.setup();
  EXPECT_GT(sim.neighbors().range().write_span(), 5);  // the multi-size search is what runs here
  const std::size_t n = sim.system().particles.owned();
  const Measurement start = measure(sim.system(), sim.neighbors());
  const std::int64_t big_id = static_cast<std::int64_t>(n - 1);
  double peak = 0.0, lowest_big = 1.0;
  Measurement m;
  const auto steps = static_cast<int>(std::ceil(0.04 / sim.system().dt));
  for (int s = 1; s <= steps; ++s) {
    sim.step();
    if (s % 1000 == 0) {
      m = measure(sim.system(), sim.neighbors());
      peak = std::max(peak, m.energy.kinetic());
      EXPECT_EQ(touching_pairs_missing_from_list(sim), 0) << "step " << s;
      const auto& p = sim.system().particles;
      lowest_big = std::min(lowest_big, p.position[test::index_of(sim.system(), big_id)].z);
    }
  }
  const auto& p = sim.system().particles;
  ASSERT_TRUE(all_finite(p));
  ASSERT_EQ(p.owned(), n);
  for (std::size_t i = 0; i < n; ++i) {
    // Every grain in the box, none through the floor or a side.
    EXPECT_GT(p.position[i].z, 0.5 * p.radius[i]) << "grain " << p.id[i];
    EXPECT_GT(p.position[i].x, 0.0);
    EXPECT_LT(p.position[i].x, L);
    EXPECT_GT(p.position[i].y, 0.0);
    EXPECT_LT(p.position[i].y, L);
  }
  // The large grain lands in the bed (it pushes the two layers of small grains aside), never
  // through the floor. It does not come to rest within 40 ms: it keeps hopping about a small-grain
  // diameter with an apparent restitution near 0.9, because each dashpot is set from its pair's
  // reduced mass (≈ the small grain's, physics.md) and damps the 8000 times heavier grain little.
  // No energy appears on the way: the kinetic energy stays below the potential energy released.
  // (The energy books close only to ~20 % here: at half the stable step the dashpot's first-order
  // bookkeeping error is large, docs/reliability.md.)
  EXPECT_LT(p.position[test::index_of(sim.system(), big_id)].z, 0.6e-3 + big);
  EXPECT_GT(lowest_big, big);
  const double released = start.energy.gravity_potential - m.energy.gravity_potential;
  EXPECT_GT(released, 0.0);
  EXPECT_LT(peak, released);
}

TEST(HardCases, CoincidentCentresArePushedApartAlongAFixedAxisWithoutNaN) {
  test::SystemBuilder b({test::glass()}, "linear", "spring", "none");
  b.all_pairs([](PairProperties& p) { p.normal_stiffness = 1e3; });
  b.grain(0, kR, {0.001, 0.002, 0.003}).grain(0, kR, {0.001, 0.002, 0.003});
  Simulation sim(b.build(), 1e-4);
  sim.setup();
  for (int s = 0; s < 2000; ++s) sim.step();
  const auto& p = sim.system().particles;
  ASSERT_TRUE(all_finite(p));
  const std::size_t i = test::index_of(sim.system(), 0), j = test::index_of(sim.system(), 1);
  EXPECT_GT(norm(p.position[i] - p.position[j]), 2 * kR);  // apart
  EXPECT_EQ(p.position[i].x, p.position[j].x);             // along z only (the fallback normal)
  EXPECT_EQ(p.position[i].y, p.position[j].y);
  EXPECT_EQ(p.velocity[i].z, -p.velocity[j].z);            // momentum conserved exactly
}

TEST(HardCases, GrainsExactlyOnCellFacesAndTheDomainEdgeFindTheirContacts) {
  // A row of touching grains with every centre on a cell face or the domain's upper corner; the
  // contacts found must be those a brute-force search finds, and the forces stay finite.
  test::SystemBuilder b({test::glass()}, "linear", "spring", "none");
  b.sys.domain_lo = {0, 0, 0};
  b.sys.domain_hi = {0.024, 0.024, 0.024};
  System probe = b.build();
  probe.particles.add(0, 0, kR, 2546, {0.012, 0.012, 0.012});
  const NeighborSearch nb(probe, 0.2e-3);
  const Vec3 h = nb.grid().cell_size();
  const auto dims = nb.grid().dims();
  for (int k = 1; k < dims[0]; ++k) {
    const double x = k * h.x;  // a face between cells k−1 and k
    b.grain(0, kR, {x, 0.012, 0.012}).grain(0, kR, {x, 0.012 + 2 * kR - 1e-6, 0.012});
  }
  b.grain(0, kR, b.sys.domain_hi).grain(0, kR, b.sys.domain_hi - Vec3{0, 0, 2 * kR - 1e-6});
  Simulation sim(b.build(), 0.2e-3);
  sim.setup();
  const auto& p = sim.system().particles;
  int touching = 0;
  for (std::size_t i = 0; i < p.owned(); ++i)
    for (std::size_t j = i + 1; j < p.owned(); ++j) touching += norm(p.position[i] - p.position[j]) < p.radius[i] + p.radius[j];
  EXPECT_EQ(measure(sim.system(), sim.neighbors()).contacts.pair_contacts, touching);
  EXPECT_GE(touching, dims[0]);
  for (int s = 0; s < 100; ++s) sim.step();
  EXPECT_TRUE(all_finite(p));
}

TEST(HardCases, BridgeDrivenThroughItsRuptureDistanceManyTimesConservesWater) {
  // Two wet grains driven apart and together 60 times: each cycle a bridge forms on contact, is
  // held for 20 steps at exactly the rupture distance, breaks beyond it and gives its water back.
  test::SystemBuilder b({test::glass()}, "linear", "none", "capillary");
  b.all_pairs([](PairProperties& p) {
    p.normal_stiffness = 1e6;
    p.bridge_volume = 1e-9;
    p.bridge_water_from_grains = true;
  });
  b.grain(0, kR, {-kR, 0, 0}).grain(0, kR, {kR, 0, 0});
  System sys = b.build();
  sys.particles.water[0] = 1e-10;
  sys.particles.water[1] = 2e-10;
  const double rupture = std::cbrt(3e-10);  // Lian et al. (1993) at θ = 0: V^(1/3)
  Simulation sim(std::move(sys), 1.5 * rupture);
  sim.setup();
  const double total = water_budget(sim.system(), sim.neighbors()).total();
  auto& p = sim.system().particles;
  // Gap schedule of one cycle: from −1 µm (touching) to the rupture distance, hold, on to 1.3×, back.
  std::vector<double> gaps;
  const int ramp = 400;
  for (int s = 0; s <= ramp; ++s) gaps.push_back(-1e-6 + (rupture + 1e-6) * s / ramp);
  for (int s = 0; s < 20; ++s) gaps.push_back(rupture);
  for (int s = 0; s <= ramp; ++s) gaps.push_back(rupture + 0.3 * rupture * s / ramp);
  for (int s = ramp; s >= 0; --s) gaps.push_back(-1e-6 + 1.3 * (rupture + 1e-6) * s / ramp);
  int formed = 0, broken = 0;
  std::int64_t bridges = water_budget(sim.system(), sim.neighbors()).bridges;
  double worst = 0.0;
  for (int cycle = 0; cycle < 60; ++cycle) {
    for (double gap : gaps) {
      for (std::size_t i = 0; i < 2; ++i) {
        p.position[i] = {(p.id[i] == 0 ? -1.0 : 1.0) * (kR + 0.5 * gap), 0, 0};
        p.velocity[i] = {};
      }
      sim.step();
      const WaterBudget w = water_budget(sim.system(), sim.neighbors());
      formed += w.bridges > bridges;
      broken += w.bridges < bridges;
      bridges = w.bridges;
      worst = std::max(worst, std::abs(w.total() - total) / total);
      ASSERT_TRUE(all_finite(p));
    }
  }
  EXPECT_GE(formed, 59);
  EXPECT_GE(broken, 59);
  EXPECT_LT(worst, 1e-15);
}

// 150 glass beads (E = 62 GPa, Hertz–Mindlin) pressed by a lid at σ = 1 MPa with dt a fraction
// of the stable limit `sable check` reports (the Rayleigh step). Returns the state at the end.
struct Pressed {
  Measurement m;
  Wall lid;
  bool finite = false;
  double dt = 0.0;
};
Pressed press_at_one_megapascal(double fraction_of_stable_limit) {
  test::SystemBuilder b({test::glass(), test::steel()}, "hertz", "spring", "none");
  RandomStream rng(5);
  const double a = 2 * kR + 0.05e-3, L = 5 * a, sigma = 1e6;
  lattice(b, 5, 5, 6, kR, a, {0.5 * a, 0.5 * a, kR + 0.05e-3}, 0.02e-3, rng);
  open_box(b, L, 0.04, 1);
  const double top = kR + 0.05e-3 + 5 * a + kR + 0.2e-3;
  b.wall("lid", Plane{{0, 0, top}, {0, 0, -1}}, 1);
  System sys = b.build();
  const double load = sigma * L * L;
  // The lid: 10 g, its speed capped near 5 cm/s by a damper while it closes (as the preparation does).
  sys.walls.back().motion = LoadControl{{0, 0, -1}, load, 0.01, load / 0.05};
  sys.dt = fraction_of_stable_limit * time_step_report(sys).stable_limit;
  Simulation sim(std::move(sys), 0.2e-3);
  sim.setup();
  const auto steps = static_cast<int>(std::ceil(0.035 / sim.system().dt));
  for (int s = 1; s <= steps; ++s) sim.step();
  return {measure(sim.system(), sim.neighbors()), sim.system().walls.back(), all_finite(sim.system().particles),
          sim.system().dt};
}

TEST(HardCases, HertzPackingUnderOneMegapascalComesToRestBelowThePackingStep) {
  const Pressed r = press_at_one_megapascal(0.5);
  const double load = r.lid.force.z;  // the grains push the lid up
  ASSERT_TRUE(r.finite);
  EXPECT_NEAR(r.lid.force.z, 1e6 * std::pow(5 * (2 * kR + 0.05e-3), 2), 0.02 * load) << "the packing carries the load";
  EXPECT_LT(std::abs(r.lid.velocity.z), 1e-4);
  EXPECT_LT(r.m.energy.kinetic(), 1e-3 * r.m.energy.elastic);
  EXPECT_LT(r.m.contacts.max_overlap_ratio, 0.02);
  EXPECT_LT(r.dt, r.m.contacts.packing_step);
}

TEST(HardCases, AtNineTenthsOfTheRayleighStepThePackingStepFlagsTheLoadedPacking) {
  // Under 1 MPa, 0.9 of the Rayleigh step is above the packing's bound: the packing does not come
  // to rest (numerical heating keeps its kinetic energy at ~10 % of the elastic energy). The bound
  // the runner warns with must see it.
  const Pressed r = press_at_one_megapascal(0.9);
  ASSERT_TRUE(r.finite);
  EXPECT_GT(r.dt, r.m.contacts.packing_step);
  EXPECT_GT(r.m.energy.kinetic(), 1e-2 * r.m.energy.elastic) << "it did come to rest: the bound is too strict";
}

}  // namespace
}  // namespace sable
