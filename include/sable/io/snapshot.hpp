// HDF5 snapshots of the full state, in the layout of docs/output-format.md:
//   /particles/{id, material, radius, position, velocity, angular_velocity, force, torque, water}
//   /contacts/{i, j, normal, normal_force, tangential_force, cohesion_force, overlap, history}
//   /wall_contacts/{particle, wall, ...same...}
//   /walls/{name, displacement, velocity, force, torque}
//   attributes on /: step, time, dt, version, scene (the scene text), laws.
// Written under a temporary name and renamed when complete.
#pragma once

#include <cstdint>
#include <string>

#include "sable/sim/neighbor_search.hpp"
#include "sable/sim/system.hpp"

namespace sable {

// The path of the snapshot of a step in a run folder: DIR/snapshots/step_NNNNNNNNNN.h5
std::string snapshot_path(const std::string& run_dir, std::int64_t step);

void write_snapshot(const std::string& path, const System& sys, const NeighborSearch& nb, const std::string& scene_text);

}  // namespace sable
