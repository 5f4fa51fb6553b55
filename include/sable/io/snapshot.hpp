// HDF5 snapshots of the full state, written by all ranks into one file (docs/output-format.md):
//   /particles/<field>     every saved field of ParticleStore (id, material, radius, position, ...)
//   /contacts/{i, j, normal, normal_force, tangential_force, cohesion_force, overlap, history}
//   /wall_contacts/{particle, wall, ...same...}
//   /history/pairs/{a, b, state}, /history/walls/{particle, wall, state}: what a restart needs
//   /walls/{displacement, velocity, force, torque, work, shift_at_build}, attribute names
//   attributes on /: format, version, step, time, dt, scene (the scene text), laws, stage, ...
// Rows are stacked in rank order; use /particles/id to identify grains. Written under a
// temporary name and renamed when complete, so a crash leaves the previous snapshot valid.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sable/sim/neighbor_search.hpp"
#include "sable/sim/system.hpp"

namespace sable {

inline constexpr const char* kSnapshotFormat = "sable-snapshot-2";

// Where a run stands when a snapshot is taken (for a restart).
struct RunPosition {
  std::int64_t stage = 0;       // index of the stage being run
  std::int64_t stage_step = 0;  // steps of that stage done
  double stage_start = 0.0;     // s, the time the stage started
  // What the run has gathered so far and its continuation needs (the direct shear test's starting
  // height, peak stress, ...): written as attributes carried.<name>, listed in 'carried'.
  std::vector<std::pair<std::string, double>> carried;
  // The value carried under `name`; InputError naming `file` if the snapshot has none.
  double value(const std::string& name, const std::string& file) const;
};

// The path of the snapshot of a step in a run folder: DIR/snapshots/step_NNNNNNNNNN.h5
std::string snapshot_path(const std::string& run_dir, std::int64_t step);

// Collective over sys.comm. A diagnosis (why a run stopped) marks a diagnostic snapshot of a
// failed step: readable like any other, refused by --restart.
void write_snapshot(const std::string& path, const System& sys, const NeighborSearch& nb, const std::string& scene_text,
                    const RunPosition& at = {}, const std::string& diagnosis = "");

// DIR/diagnostic_step_NNNNNNNNNN.h5, beside the snapshots folder.
std::string diagnostic_path(const std::string& run_dir, std::int64_t step);

// Rewrites DIR/snapshots.xdmf listing the given snapshot files (relative to DIR) as a time series
// of points with their radius, velocity and id, for ParaView. Rank 0 only.
void write_xdmf(const std::string& run_dir, const std::vector<std::string>& snapshots, const std::vector<double>& times,
                const std::vector<std::int64_t>& grains);

}  // namespace sable
