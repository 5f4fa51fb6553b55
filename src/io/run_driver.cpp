#include "sable/io/run_driver.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "sable/core/error.hpp"
#include "sable/io/output_dir.hpp"

namespace sable {

RunDriver::RunDriver(Simulation& sim, std::string dir, std::string scene_text)
    : sim_(sim), dir_(std::move(dir)), scene_text_(std::move(scene_text)) {}

RunEnd RunDriver::run(std::int64_t count) {
  const System& sys = sim_.system();
  steps_ = 0;
  while (steps_ < count) {
    std::int64_t n = count - steps_;
    for (const auto& t : triggers_) n = std::min(n, t.steps_to_next(sys.step));
    try {
      steps_ += sim_.advance(n);
    } catch (const StepFailure& e) {
      // Every rank is here: keep the failed state for a look (ParaView, h5py) and say where it is.
      if (!writes()) throw;
      const std::string path = diagnostic_path(dir_, sys.step);
      sim_.sync_ghosts();
      write_snapshot(path, sys, sim_.neighbors(), scene_text_, position_(), e.what());
      throw StepFailure(std::string(e.what()) + "\ndiagnostic snapshot of the failed step: " + path);
    }
    bool end = false;
    for (const auto& t : triggers_)
      if (t.due(sys.step)) end = t.fire() || end;
    if (sim_.stop_requested()) {
      if (writes() && checkpoints_) {
        snapshot();
        checkpoint_ = snapshot_path(dir_, sys.step);
      }
      return RunEnd::stopped;
    }
    if (end) return RunEnd::ended;
  }
  return RunEnd::done;
}

void RunDriver::snapshot() {
  const System& sys = sim_.system();
  if (!writes() || last_snapshot_step_ == sys.step) return;
  auto t = sim_.timer().time(Phase::output);
  sim_.sync_ghosts();
  const std::string path = snapshot_path(dir_, sys.step);
  write_snapshot(path, sys, sim_.neighbors(), scene_text_, position_());
  last_snapshot_step_ = sys.step;
  files_.push_back(std::filesystem::relative(path, dir_).string());
  times_.push_back(sys.time);
  grains_.push_back(sys.comm.sum(static_cast<std::int64_t>(sys.particles.owned())));
  if (sys.comm.root()) write_xdmf(dir_, files_, times_, grains_);
}

std::string open_run_folder(const Comm& comm, const std::string& explicit_dir, const std::string& scene_name,
                            const std::string& scene_text) {
  const std::string dir = prepare_output_dir(comm, explicit_dir, scene_name);
  if (comm.root()) {
    write_file_atomically(dir + "/scene.yaml", scene_text);
    std::fprintf(stderr, "[sable] results go to %s\n", dir.c_str());
  }
  return dir;
}

}  // namespace sable
