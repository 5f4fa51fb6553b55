// Runs a scene's stages: applies each stage's settings, steps until its duration or a stop
// condition, writes the series and the snapshots, reports progress.
#pragma once

#include <csignal>
#include <string>
#include <vector>

#include "sable/io/checkpoint.hpp"
#include "sable/io/phase_spread.hpp"
#include "sable/scene/scene.hpp"
#include "sable/sim/measure.hpp"
#include "sable/sim/simulation.hpp"

namespace sable {

struct RunOptions {
  std::string out_dir;           // "" → results/<scene name>[-N]
  bool allow_unstable_dt = false;
  bool progress_bar = false;     // a live bar (on a terminal); else plain log lines
  bool write_outputs = true;     // false: run in memory only (tests, benchmarks)
  // Each step's phase seconds, one file per rank: <out>/step_times.rank<R>.csv (Simulation::keep_step_times).
  bool step_times = false;
  // Set (by a signal handler, app/stop_signals.hpp) to ask the run to stop after the current
  // step with a checkpoint; its value is the signal's number.
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct RunSummary {
  std::string out_dir;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;  // the whole run: setup, steps, output
  double loop_seconds = 0.0;  // the stepping loops alone (steps and their in-run output)
  double particle_steps_per_second = 0.0;  // grains × steps / loop_seconds
  PhaseTimer phases;  // the time of each phase in the stepping loops, on this rank
  PhaseSpread phase_spread;  // the same over the ranks
  HaloStats halo;            // the partition's counts at the end (several ranks)
  Measurement final_state;
  std::vector<std::string> warnings;
  // A run stopped on request: the snapshot to continue from (sable run --restart).
  bool stopped = false;
  std::string checkpoint;
  std::int64_t final_step = 0;
  std::int64_t grains = 0;
};

// Refuses (InputError) a time step above the stable limit unless allowed.
void check_time_step(const Scene& scene, bool allow_unstable);

// Applies stage k's interactions, wall motions and gravity to the simulation.
void apply_stage(const Scene& scene, std::size_t k, Simulation& sim);

// The scene's system moves into the simulation (no second copy of the grains); the rest of the
// scene stays as it was.
RunSummary run_scene(Scene&& scene, const RunOptions& opt);
// The same on a simulation made from the scene by the caller, who keeps it afterwards.
RunSummary run_stages(const Scene& scene, Simulation& sim, const RunOptions& opt);
// Continues the run a snapshot (read_checkpoint) was taken of, with the same bits as if it had never stopped (on
// any number of ranks and threads). The scene is the snapshot's own unless one is given, which
// must then be the same.
RunSummary resume_run(Checkpoint&& cp, const std::string& scene_file, const RunOptions& opt);

}  // namespace sable
