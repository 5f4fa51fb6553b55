// SIGINT and SIGTERM (Ctrl-C, scancel, a batch system's time limit) ask a run to stop after the
// step it is in, write a checkpoint and exit; a second signal of either kind ends the process at
// once (the default action). Before the run is armed (reading the scene, placing its grains,
// `sable check`) a signal ends the process at once with exit code 128 + its number: nothing has
// been written, and those phases do not look at the flag. SIGKILL cannot be caught: snapshots are written under a temporary
// name and renamed when complete, so the last one stays valid.
#pragma once

#include <csignal>

namespace sable {

// Installs the handlers for its lifetime (one instance per process; the handler's flag is the
// one piece of process-wide state sable has, as a signal handler can reach nothing else).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // 0 until a signal arrives, then its number.
  const volatile std::sig_atomic_t* flag() const;
  // From now on a signal asks the run to stop after its step (call when it starts stepping or
  // writing: its loops read flag()).
  void arm() const;
  int received() const { return *flag(); }

 private:
  struct sigaction old_int_{}, old_term_{};
};

}  // namespace sable
