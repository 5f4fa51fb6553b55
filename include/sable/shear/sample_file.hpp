// A prepared sample: the grains at rest under the normal load and the walls' positions, written
// once and read by every shear run of the same preparation (HDF5, format "sable-sample-1").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sable/core/vec3.hpp"
#include "sable/sim/system.hpp"

namespace sable {

struct SampleState {
  std::string key;                   // digest of the preparation (DirectShearScene::preparation_key)
  double preparation_friction = 0.0;
  double solid_fraction = 0.0;
  std::vector<double> trial_friction, trial_solid_fraction;  // the search, in order
  std::vector<std::int64_t> id;
  std::vector<std::int32_t> material, contact_count;
  std::vector<double> radius;
  std::vector<Vec3> position, velocity, angular_velocity;
  std::vector<Vec3> wall_displacement, wall_velocity;  // in the order of System::walls
};

// The state of sys's grains and walls.
SampleState capture_sample(const System& sys);
// Puts a state into a system built from the same scene; clock, energies and works start at zero.
void restore_sample(const SampleState& s, System& sys, const std::string& file);

// Atomic (temporary file and rename).
void write_sample(const std::string& path, const SampleState& s);
// Throws InputError naming the file and the reason: missing, unreadable, not a sample, another
// format version, or prepared for another scene (key differs from `expected_key`).
SampleState read_sample(const std::string& path, const std::string& expected_key);

}  // namespace sable
