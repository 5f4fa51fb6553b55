// The loop around Simulation::advance that every kind of run shares (a scene's stages,
// app/runner.cpp; the direct shear test, shear/direct_shear.cpp): triggers at step intervals
// (series rows, stop conditions, progress, snapshots), the snapshots with their XDMF time series,
// the diagnostic snapshot of a failed step and the checkpoint when a stop is asked for.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sable/io/snapshot.hpp"
#include "sable/sim/simulation.hpp"

namespace sable {

// An action after every step whose number, counted from step `origin`, is a multiple of `every`.
// It returns true to end the current RunDriver::run early (a stop condition met).
struct Trigger {
  std::int64_t every = 1;
  std::int64_t origin = 0;
  std::function<bool()> fire;

  bool due(std::int64_t step) const { return (step - origin) % every == 0; }
  std::int64_t steps_to_next(std::int64_t step) const { return every - (step - origin) % every; }
};

enum class RunEnd {
  done,     // every step asked for
  ended,    // a trigger ended it
  stopped,  // a stop was asked for (a signal): a checkpoint is written if the run writes
};

class RunDriver {
 public:
  // dir: the run's folder; empty, nothing is written (tests, benchmarks). A failed step leaves a
  // diagnostic snapshot there; a stop, a checkpoint (unless checkpoints are off).
  RunDriver(Simulation& sim, std::string dir, std::string scene_text);

  // Where the run stands after the current step, for snapshots (a restart continues from it).
  void set_position(std::function<RunPosition()> position) { position_ = std::move(position); }
  // Runs that cannot be continued (the direct shear preparation) write no checkpoint at a stop.
  void set_checkpoints(bool on) { checkpoints_ = on; }
  // Triggers fire in the order they were added.
  void add(Trigger t) { triggers_.push_back(std::move(t)); }
  void clear() { triggers_.clear(); }

  // Up to `count` steps, as few advance() calls as the triggers allow; steps() says how many.
  // A failed step rethrows its StepFailure on every rank, naming the diagnostic snapshot.
  RunEnd run(std::int64_t count);
  std::int64_t steps() const { return steps_; }

  // A snapshot of this step at position(), unless it has one; appended to DIR/snapshots.xdmf.
  // Collective.
  void snapshot();
  // The snapshot of the stop (RunEnd::stopped); empty if nothing is written.
  const std::string& checkpoint() const { return checkpoint_; }
  bool writes() const { return !dir_.empty(); }

 private:
  Simulation& sim_;
  std::string dir_, scene_text_;
  std::function<RunPosition()> position_ = [] { return RunPosition{}; };
  bool checkpoints_ = true;
  std::vector<Trigger> triggers_;
  std::int64_t steps_ = 0;
  std::string checkpoint_;
  // The snapshots so far, for the XDMF time series.
  std::vector<std::string> files_;
  std::vector<double> times_;
  std::vector<std::int64_t> grains_;
  std::int64_t last_snapshot_step_ = -1;
};

// Creates the run's folder (prepare_output_dir: new or empty) and writes the scene text into it
// as scene.yaml; says where on rank 0. Returns the folder.
std::string open_run_folder(const Comm& comm, const std::string& explicit_dir, const std::string& scene_name,
                            const std::string& scene_text);

}  // namespace sable
