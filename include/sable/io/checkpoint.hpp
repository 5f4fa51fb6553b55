// Reading a snapshot back to continue a run (`sable run --restart SNAPSHOT`). Each rank reads an
// equal slice of the grains (the first rebuild sends them to their owners) and the whole contact
// history. Every refusal is an InputError naming the file and the reason: missing, not HDF5 or
// truncated, another format or version, or a scene that is not the one the snapshot was run with.
#pragma once

#include <string>
#include <vector>

#include "sable/io/snapshot.hpp"
#include "sable/neighbor/contact_history.hpp"
#include "sable/parallel/comm.hpp"
#include "sable/sim/system.hpp"

namespace sable {

struct WallState {
  std::string name;
  Vec3 displacement, velocity, force, torque, shift_at_build;
  double work = 0.0;
};

struct Checkpoint {
  std::string path;
  std::string scene_text;
  std::string laws;  // normal/tangential/cohesion
  std::int64_t step = 0;
  double time = 0.0;
  double dt = 0.0;
  RunPosition at;
  std::int64_t grains = 0;
  ParticleStore particles;  // this rank's slice, all owned
  std::vector<WallState> walls;
  HistoryArchives history;
  std::string diagnosis;  // non-empty for a diagnostic snapshot of a failed step (not to continue from)
};

// `command` begins each refusal's message: the flag or command that named the file.
Checkpoint read_checkpoint(const std::string& path, const Comm& comm, const std::string& command = "--restart");

// InputError unless the run may go on from the checkpoint: not from a diagnostic snapshot of a
// failed step.
void refuse_diagnostic(const Checkpoint& cp);

// Puts the checkpoint's particles, walls, clock and time step into a system built from the same
// scene (InputError if the scene's walls or laws differ from the snapshot's).
void restore_checkpoint(Checkpoint& cp, System& sys);

}  // namespace sable
