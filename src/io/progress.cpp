#include "sable/io/progress.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdio>

namespace sable {

namespace {

// The terminal's columns (80 when it does not say): a line longer than that wraps, and every
// redraw of the bar would then scroll a new line.
std::size_t terminal_columns() {
  winsize w{};
  if (ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return w.ws_col;
  return 80;
}

}  // namespace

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
    char head[64];
    std::snprintf(head, sizeof head, "[%s] %5.1f%% ", bar.c_str(), 100.0 * fraction);
    std::string line = std::string(head) + label + " | " + figures + " | elapsed " + format_duration(elapsed) +
                       " ETA " + format_duration(eta);
    // Cut to the terminal's width, the figures first: the bar, the fraction and the ETA stay.
    const std::size_t columns = terminal_columns() - 1;
    if (line.size() > columns) {
      line = std::string(head) + label + " | ETA " + format_duration(eta);
      if (line.size() > columns) line.resize(columns);
    }
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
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
