// Wall-clock time spent in each named phase of the time step.
#pragma once

#include <array>
#include <chrono>
#include <string_view>

namespace sable {

enum class Phase { integrate, guard, neighbor, exchange, contact_forces, measure, output, count };

inline constexpr std::array<std::string_view, static_cast<int>(Phase::count)> kPhaseNames = {
    "integrate", "guard", "neighbor", "exchange", "contact_forces", "measure", "output"};

class PhaseTimer {
 public:
  class Scope {
   public:
    Scope(PhaseTimer& t, Phase p) : t_(t), p_(p), start_(std::chrono::steady_clock::now()) {}
    ~Scope() { t_.seconds_[static_cast<int>(p_)] += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    PhaseTimer& t_;
    Phase p_;
    std::chrono::steady_clock::time_point start_;
  };
  Scope time(Phase p) { return Scope(*this, p); }
  double seconds(Phase p) const { return seconds_[static_cast<int>(p)]; }
  void set_seconds(Phase p, double s) { seconds_[static_cast<int>(p)] = s; }
  // Seconds timed in `from` that were spent on `to` (a phase nested in another's scope).
  void shift(Phase from, Phase to, double s) {
    seconds_[static_cast<int>(from)] -= s;
    seconds_[static_cast<int>(to)] += s;
  }
  // The time spent in each phase since `earlier`, a copy of this timer taken before.
  PhaseTimer since(const PhaseTimer& earlier) const {
    PhaseTimer d;
    for (std::size_t k = 0; k < seconds_.size(); ++k) d.seconds_[k] = seconds_[k] - earlier.seconds_[k];
    return d;
  }
  PhaseTimer& operator+=(const PhaseTimer& o) {
    for (std::size_t k = 0; k < seconds_.size(); ++k) seconds_[k] += o.seconds_[k];
    return *this;
  }
  double total() const {
    double s = 0.0;
    for (double v : seconds_) s += v;
    return s;
  }

 private:
  std::array<double, static_cast<int>(Phase::count)> seconds_{};
};

}  // namespace sable
