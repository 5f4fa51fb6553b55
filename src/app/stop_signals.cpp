#include "sable/app/stop_signals.hpp"

#include <unistd.h>

namespace sable {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_armed = 0;  // a run is stepping: a signal asks it to stop with a checkpoint

extern "C" void on_stop_signal(int sig) {
  if (g_armed == 0) {
    // Reading, placing grains, checking: nothing worth a checkpoint yet, and no loop that looks
    // at the flag. End now, as the shell reports a process a signal ended.
    static const char early[] = "\nsable: stopped by a signal before the run began; nothing was written\n";
    [[maybe_unused]] const ssize_t e = write(STDERR_FILENO, early, sizeof early - 1);
    _exit(128 + sig);
  }
  g_stop_signal = sig;
  // Only async-signal-safe calls here: write(2) and resetting the action.
  static const char msg[] = "\nsable: stopping after this step and writing a checkpoint (signal again to end at once)\n";
  [[maybe_unused]] const ssize_t w = write(STDERR_FILENO, msg, sizeof msg - 1);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(SIGINT, &dfl, nullptr);
  sigaction(SIGTERM, &dfl, nullptr);
}

}  // namespace

StopSignals::StopSignals() {
  g_stop_signal = 0;
  g_armed = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // file writes and MPI calls in progress carry on
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

const volatile std::sig_atomic_t* StopSignals::flag() const { return &g_stop_signal; }

void StopSignals::arm() const { g_armed = 1; }

}  // namespace sable
