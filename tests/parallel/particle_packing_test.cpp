// The bytes of the ghost exchange: the every-step update packed field after field lands, bit for
// bit, in the slots it is unpacked into, leaves every other field of those slots as it was, and
// is refused if its size does not fit the slots. Serial: runs on every rank alike.
#include <gtest/gtest.h>

#include <cstring>

#include "sable/core/error.hpp"
#include "sable/parallel/particle_packing.hpp"

namespace sable {
namespace {

ParticleStore grains(int n, double shift) {
  ParticleStore p;
  for (int k = 0; k < n; ++k) {
    const double s = shift + k;
    p.add(k, 0, 1e-3 * (1 + 0.01 * s), 2500, {s, 2 * s, 3 * s}, {0.1 * s, -0.2 * s, 0.3 * s}, {s / 3, s / 7, -s / 11});
    p.water.back() = 1e-12 * s;
    p.contact_count.back() = k + 1;
    p.force.back() = {s, s, s};
  }
  return p;
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

const Carry kEveryField = Carry::ghost_update(FieldSet::all());

// Each every-step field of the store is one StepField, and each StepField one field: a law's
// partner_fields name exactly the storage the ghost update carries.
TEST(ParticlePacking, EveryStepFieldOfTheStoreIsNamedByExactlyOneStepField) {
  const ParticleStore p;
  int every_step = 0;
  FieldSet named;
  p.for_each_field([&](const FieldInfo& f, const auto&) {
    if (f.ghost != GhostCarry::every_step) return;
    ++every_step;
    EXPECT_FALSE(named.contains(f.step)) << f.name << " names a StepField another field names";
    named = named | FieldSet{f.step};
  });
  EXPECT_EQ(named, FieldSet::all());
  EXPECT_EQ(every_step, 5);
}

TEST(ParticlePacking, TheEveryStepFieldsOfTheSentGrainsLandInTheirSlotsBitForBit) {
  ParticleStore from = grains(10, 0.5);
  ParticleStore to = grains(6, 100.0);
  const std::vector<std::uint32_t> which{7, 2, 9}, slots{4, 0, 5};
  std::vector<std::byte> bytes;
  pack_fields(from, which, kEveryField, bytes);
  EXPECT_EQ(bytes.size(), which.size() * packed_bytes(from, kEveryField));
  const ParticleStore before = to;
  unpack_fields(to, slots, kEveryField, bytes);
  for (std::size_t k = 0; k < which.size(); ++k) {
    const auto i = which[k], s = slots[k];
    EXPECT_TRUE(same_bits(to.position[s], from.position[i]));
    EXPECT_TRUE(same_bits(to.velocity[s], from.velocity[i]));
    EXPECT_TRUE(same_bits(to.angular_velocity[s], from.angular_velocity[i]));
    EXPECT_TRUE(same_bits(to.water[s], from.water[i]));
    EXPECT_EQ(to.contact_count[s], from.contact_count[i]);
    // Fields a ghost keeps from its build (or never carries) are untouched.
    EXPECT_TRUE(same_bits(to.radius[s], before.radius[s]));
    EXPECT_EQ(to.id[s], before.id[s]);
    EXPECT_TRUE(same_bits(to.force[s], before.force[s]));
  }
  for (const std::uint32_t s : {1u, 2u, 3u}) {  // slots not written
    EXPECT_TRUE(same_bits(to.position[s], before.position[s]));
    EXPECT_TRUE(same_bits(to.velocity[s], before.velocity[s]));
  }
}

TEST(ParticlePacking, AnUpdateOfTheKinematicsCarriesTheMotionAndLeavesTheGhostsWaterAndContactCounts) {
  ParticleStore from = grains(10, 0.5);
  ParticleStore to = grains(6, 100.0);
  const std::vector<std::uint32_t> which{3, 8}, slots{5, 1};
  std::vector<std::byte> bytes;
  const Carry motion = Carry::ghost_update({StepField::position, StepField::velocity, StepField::angular_velocity});
  pack_fields(from, which, motion, bytes);
  // Position, velocity and spin: 72 bytes a grain, the water (8) and the contact count (4) left out.
  EXPECT_EQ(packed_bytes(from, motion), 9 * sizeof(double));
  EXPECT_EQ(packed_bytes(from, kEveryField), 10 * sizeof(double) + sizeof(std::int32_t));
  EXPECT_EQ(packed_bytes(from, Carry::ghost_update({StepField::contact_count})), sizeof(std::int32_t));
  EXPECT_EQ(bytes.size(), which.size() * packed_bytes(from, motion));
  const ParticleStore before = to;
  unpack_fields(to, slots, motion, bytes);
  for (std::size_t k = 0; k < which.size(); ++k) {
    const auto i = which[k], s = slots[k];
    EXPECT_TRUE(same_bits(to.position[s], from.position[i]));
    EXPECT_TRUE(same_bits(to.velocity[s], from.velocity[i]));
    EXPECT_TRUE(same_bits(to.angular_velocity[s], from.angular_velocity[i]));
    EXPECT_TRUE(same_bits(to.water[s], before.water[s]));
    EXPECT_EQ(to.contact_count[s], before.contact_count[s]);
  }
}

TEST(ParticlePacking, AnUpdateOfTheWrongSizeIsRefused) {
  ParticleStore from = grains(4, 0.0);
  ParticleStore to = grains(4, 0.0);
  std::vector<std::byte> bytes;
  pack_fields(from, std::vector<std::uint32_t>{0, 1}, kEveryField, bytes);
  EXPECT_THROW(unpack_fields(to, std::vector<std::uint32_t>{0, 1, 2}, kEveryField, bytes), RunError);
  bytes.pop_back();
  EXPECT_THROW(unpack_fields(to, std::vector<std::uint32_t>{0, 1}, kEveryField, bytes), RunError);
}

}  // namespace
}  // namespace sable
