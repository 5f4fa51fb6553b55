// Every combination of the registry's normal, tangential and cohesion laws gives, on any number of
// ranks and threads, the bits of one rank on one thread, whether the contacts are probed (ghosts
// brought up to date, a measurement) after every step or every 1000. A dense packing of two
// materials, jostled so that contacts form, slide and break across the ranks' boundaries; wet
// laws with water from the grains. Run under mpirun over 1–4 ranks × 1–2 threads by ctest
// (tests/CMakeLists.txt), so the grid is those runs times the law combinations below; a law
// added to the registry joins it.
#include <gtest/gtest.h>
#include <omp.h>

#include <string>
#include <tuple>
#include <vector>

#include "sable/core/random.hpp"
#include "sable/laws/law_registry.hpp"
#include "support/rank_outcome.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

using Laws = std::tuple<std::string, std::string, std::string>;  // normal, tangential, cohesion

std::vector<Laws> every_combination() {
  std::vector<Laws> all;
  for (const auto& n : law_names<NormalModel>())
    for (const auto& t : law_names<TangentialModel>())
      for (const auto& c : law_names<CohesionModel>()) all.emplace_back(n, t, c);
  return all;
}

// 7 × 7 × 7 grains of radii 0.999–1.000 mm on a lattice of 1.998 mm in the box of its faces, so
// that every neighbour and wall overlaps by up to 2 µm: a jammed packing whose contacts hold
// across the ranks' boundaries. Every third grain is
// steel; they jostle at up to 0.05 m/s with spins, under gravity, on a sliding floor.
System jostled_lattice(const Comm& comm, const Laws& laws) {
  constexpr int nx = 7, ny = 7, nz = 7;
  constexpr double a = 1.998e-3, L = nx * a;
  const auto& [normal, tangential, cohesion] = laws;
  test::SystemBuilder b({test::glass(), test::steel()}, normal, tangential, cohesion);
  b.all_pairs([](PairProperties& p) {
    p.friction = 0.3;
    p.bridge_volume = 5e-11;
    p.bridge_water_from_grains = true;
    p.cohesion_force = 5e-4;
    p.cohesion_distance = 5e-5;
  });
  RandomStream rng(11);
  int k = 0;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x, ++k) {
        const double r = rng.uniform(0.999e-3, 1.0e-3);
        const Vec3 v{rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)};
        const Vec3 w{rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0)};
        b.grain(k % 3 == 0 ? 1 : 0, r, {(x + 0.5) * a, (y + 0.5) * a, (z + 0.5) * a}, v, w);
      }
  b.cube_walls(L, 1);  // z0 at index 4
  System sys = b.build();
  sys.walls[4].motion = VelocityProfile::constant({0.05, 0.0, 0.0});  // the floor (z0) slides
  for (auto& w : sys.particles.water) w = 2e-11;
  sys.gravity = {0, 0, -9.81};
  sys.dt = normal == "hertz" ? 2e-7 : 5e-7;
  sys.comm = comm;
  return sys;
}

class LawGrid : public ::testing::TestWithParam<Laws> {};

TEST_P(LawGrid, EveryRankAndThreadCountAndProbeRateGivesTheBitsOfOneRankOnOneThread) {
  const Comm world = Comm::world();
  const int threads = omp_get_max_threads();
  constexpr int steps = 1500;
  omp_set_num_threads(1);
  const test::Outcome one = test::run(jostled_lattice(Comm::self(), GetParam()), steps);
  omp_set_num_threads(threads);
  EXPECT_GT(one.history.size(), 300u) << "contacts must form for the test to mean anything";
  for (const int probe_every : {1, 1000}) {
    SCOPED_TRACE("probed every " + std::to_string(probe_every) + " steps");
    const test::Outcome many =
        test::run(jostled_lattice(world, GetParam()), steps, test::work_balance(), {}, probe_every);
    test::expect_same_as_one_rank(one, many, world);
    if (world.size() > 1) {
      EXPECT_GT(many.ghost_contacts, 20) << "contacts must cross the ranks' boundaries";
    }
  }
}

std::string combination_name(const ::testing::TestParamInfo<Laws>& info) {
  return std::get<0>(info.param) + "_" + std::get<1>(info.param) + "_" + std::get<2>(info.param);
}

INSTANTIATE_TEST_SUITE_P(AllLaws, LawGrid, ::testing::ValuesIn(every_combination()), combination_name);

}  // namespace
}  // namespace sable
