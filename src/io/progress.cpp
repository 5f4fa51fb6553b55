#include "sable/io/progress.hpp"

#include <cstdio>

namespace sable {

std::string format_duration(double s) {
  if (!(s >= 0.0) || s > 1e7) return "--:--:--";
  const auto t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

void Progress::update(double fraction, const std::string& label, const std::string& figures) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : -1.0;
  if (bar_) {
    if (std::chrono::duration<double>(now - last_draw_).count() < 0.2 && fraction < 1.0) return;
    last_draw_ = now;
    const int width = 28;
    const int filled = static_cast<int>(fraction * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r\033[K[%s] %5.1f%% %s | %s | elapsed %s ETA %s", bar.c_str(), 100.0 * fraction,
                 label.c_str(), figures.c_str(), format_duration(elapsed).c_str(), format_duration(eta).c_str());
    std::fflush(stderr);
  } else if (fraction - last_logged_ >= 0.05 || fraction >= 1.0) {
    last_logged_ = fraction;
    std::fprintf(stderr, "[sable] %5.1f%% %s | %s | elapsed %s ETA %s\n", 100.0 * fraction, label.c_str(),
                 figures.c_str(), format_duration(elapsed).c_str(), format_duration(eta).c_str());
  }
}

void Progress::finish() {
  if (bar_) std::fprintf(stderr, "\n");
}

}  // namespace sable
