// Progress of a run: a one-line bar with ETA and key figures on a terminal, plain log lines otherwise.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace sable {

class Progress {
 public:
  explicit Progress(bool bar) : bar_(bar), start_(std::chrono::steady_clock::now()) {}
  // fraction of the whole run done; label: stage; figures: a short text of live values.
  void update(double fraction, const std::string& label, const std::string& figures);
  void finish();

 private:
  bool bar_;
  std::chrono::steady_clock::time_point start_;
  double last_logged_ = -1.0;
  std::chrono::steady_clock::time_point last_draw_{};
};

std::string format_duration(double seconds);

}  // namespace sable
