// With e = 1 and no friction, a dense gas of grains bouncing in a closed box conserves its energy:
// velocity Verlet keeps the error bounded, O((ω0 dt)²) per collision, with no secular drift.
#include <gtest/gtest.h>

#include <cmath>

#include "sable/core/random.hpp"
#include "sable/sim/measure.hpp"
#include "support/record.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

System elastic_gas(const std::string& normal, std::uint64_t seed) {
  const double r = 1.5e-3, L = 0.03;
  test::SystemBuilder b({test::glass(), test::steel()}, normal, "none", "none");
  b.all_pairs([](PairProperties& p) {
    p.restitution = 1.0;
    p.normal_stiffness = 1e6;
  });
  RandomStream rng(seed);
  // 448 grains on a lattice (solid fraction 0.23), random velocities of up to 0.5 m/s per axis.
  b.lattice_gas(0, r, L, {8, 8, 7}, {8.4, 8.4, 7.4}, 0.5, rng);
  b.cube_walls(L, 1);
  System sys = b.build();
  return sys;
}

TEST(Energy, ElasticFrictionlessGasConservesEnergyWithinOnePartInAThousand) {
  for (const char* law : {"linear", "hertz"}) {
    System sys = elastic_gas(law, 5);
    sys.dt = std::string(law) == "linear" ? 2e-7 : 5e-8;
    Simulation sim(std::move(sys), 2e-4);
    sim.setup();
    const double e0 = measure(sim.system(), sim.neighbors()).energy.balance();
    double worst = 0.0;
    std::int64_t collisions_seen = 0;
    for (int s = 1; s <= 20000; ++s) {
      sim.step();
      if (s % 1000 == 0) {
        const auto m = measure(sim.system(), sim.neighbors());
        worst = std::max(worst, std::abs(m.energy.balance() - e0) / e0);
        collisions_seen += m.contacts.pair_contacts + m.contacts.wall_contacts;
        EXPECT_EQ(m.energy.dissipated_damping, 0.0);
      }
    }
    EXPECT_GT(collisions_seen, 0) << law;
    EXPECT_LT(worst, 1e-3) << law;
    test::record(std::string("largest relative energy drift, ") + law, worst, 0.0, "-");
  }
}

// With dissipation the balance (kinetic + potential + elastic + dissipated − work) holds to first
// order in ω0 dt: the dashpot's power is booked with the half-step velocity it was computed from.
double damped_balance_error(double dt) {
  System sys = elastic_gas("linear", 9);
  auto v = sys.pair_properties.values();
  for (auto& p : v) p.restitution = 0.4;
  sys.pair_properties = PairTable<PairProperties>(sys.materials.size(), v);
  sys.rebind_laws();
  sys.gravity = {0, 0, -9.81};
  sys.dt = dt;
  Simulation sim(std::move(sys), 2e-4);
  sim.setup();
  const double e0 = measure(sim.system(), sim.neighbors()).energy.balance();
  const auto steps = static_cast<int>(std::lround(4e-3 / dt));
  for (int s = 0; s < steps; ++s) sim.step();
  const auto m = measure(sim.system(), sim.neighbors()).energy;
  EXPECT_GT(m.dissipated_damping, 0.01 * std::abs(e0));
  return std::abs(m.balance() - e0) / m.dissipated_damping;
}

TEST(Energy, DampedGasBalanceErrorIsFirstOrderInTimeStep) {
  const double w0_dt = std::sqrt(1e6 / (0.5 * 2546 * 4.0 / 3.0 * M_PI * std::pow(1.5e-3, 3))) * 2e-7;
  const double e1 = damped_balance_error(2e-7), e2 = damped_balance_error(1e-7);
  EXPECT_LT(e1, 10 * w0_dt);
  EXPECT_GT(e1 / e2, 1.5);
  EXPECT_LT(e1 / e2, 2.5);
  RecordProperty("balance_error_dt", std::to_string(e1));
  RecordProperty("balance_error_dt_half", std::to_string(e2));
}

// A scene that keeps no energy accounts (output.energy_accounts: false) runs the same motion to the
// bit: the accounts are bookkeeping the laws never read. Its contacts book nothing on the grains,
// and the balance it cannot know reads NaN rather than a plausible-looking number. Dry (the batched
// kernel) and cohesive (the one-at-a-time kernel), with friction and dashpots working.
System damped_frictional_gas(const std::string& cohesion, bool energy_accounts) {
  // 216 grains 0.2 mm apart, at up to 0.5 m/s per axis: each collides within a few thousand steps.
  const double r = 1.5e-3, L = 0.02;
  test::SystemBuilder b({test::glass()}, "hertz", "spring", cohesion);
  b.all_pairs([](PairProperties& p) {
    p.restitution = 0.4;
    p.friction = 0.3;
    p.cohesion_force = 1e-4;
    p.cohesion_distance = 1e-4;
  });
  RandomStream rng(11);
  b.lattice_gas(0, r, L, {6, 6, 6}, {6.4, 6.4, 6.4}, 0.5, rng);
  b.cube_walls(L, 0);
  System sys = b.build();
  sys.gravity = {0, 0, -9.81};
  sys.dt = 5e-8;
  sys.energy_accounts = energy_accounts;
  return sys;
}

TEST(Energy, WithoutEnergyAccountsTheMotionIsBitIdenticalAndNoWorkIsBooked) {
  for (const char* cohesion : {"none", "constant"}) {
    Simulation on(damped_frictional_gas(cohesion, true), 2e-4), off(damped_frictional_gas(cohesion, false), 2e-4);
    on.setup();
    off.setup();
    on.advance(8000);
    off.advance(8000);
    const auto& a = on.system().particles;
    const auto& b = off.system().particles;
    ASSERT_EQ(a.owned(), b.owned());
    double damping_booked = 0.0, cohesion_booked = 0.0;
    int booked_off = 0;  // grains with a work booked without accounts
    for (std::size_t i = 0; i < a.owned(); ++i) {
      ASSERT_EQ(a.id[i], b.id[i]);
      const auto same = [](const Vec3& u, const Vec3& v) { return u.x == v.x && u.y == v.y && u.z == v.z; };
      ASSERT_TRUE(same(a.position[i], b.position[i]) && same(a.velocity[i], b.velocity[i]) &&
                  same(a.angular_velocity[i], b.angular_velocity[i]))
          << cohesion << " grain " << i;
      if (b.dissipated_damping[i] != 0.0 || b.work_tangential[i] != 0.0 || b.work_cohesion[i] != 0.0) ++booked_off;
      damping_booked += a.dissipated_damping[i];
      cohesion_booked += std::abs(a.work_cohesion[i]);
    }
    EXPECT_EQ(booked_off, 0) << cohesion;
    EXPECT_GT(damping_booked, 0.0) << cohesion << ": the grains collided and their dashpots worked";
    if (std::string(cohesion) != "none") {
      EXPECT_GT(cohesion_booked, 0.0);
    }
    const auto mon = measure(on.system(), on.neighbors()).energy;
    const auto moff = measure(off.system(), off.neighbors()).energy;
    EXPECT_EQ(mon.kinetic(), moff.kinetic());
    EXPECT_EQ(mon.work_walls, moff.work_walls);
    EXPECT_TRUE(std::isfinite(mon.balance()));
    EXPECT_TRUE(std::isnan(moff.dissipated_damping));
    EXPECT_TRUE(std::isnan(moff.dissipated_friction));
    EXPECT_TRUE(std::isnan(moff.work_cohesion));
    EXPECT_TRUE(std::isnan(moff.balance()));
  }
}

}  // namespace
}  // namespace sable
