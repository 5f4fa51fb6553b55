#include "sable/sim/speed_balance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sable {

SpeedVerdict judge_speeds(std::span<const double> pace, std::span<const double> work, double steps, double threshold,
                          double cost) {
  if (pace.size() != work.size()) throw std::logic_error("judge_speeds: one work per rank's pace expected");
  SpeedVerdict v;
  const std::size_t n = pace.size();
  if (n < 2) return v;
  double total = 0.0, slowest = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    if (!(pace[r] > 0.0) || !(work[r] > 0.0) || !std::isfinite(pace[r]) || !std::isfinite(work[r])) return v;
    total += pace[r];
    slowest = std::max(slowest, pace[r]);
  }
  const double mean = total / static_cast<double>(n);
  v.imbalance = slowest / mean;
  v.waited = (slowest - mean) * steps;
  v.shares.resize(n);
  double mean_speed = 0.0;
  for (std::size_t r = 0; r < n; ++r) mean_speed += work[r] / pace[r] / static_cast<double>(n);
  double sum = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    v.shares[r] = std::clamp(work[r] / pace[r], 0.5 * mean_speed, 2.0 * mean_speed);
    sum += v.shares[r];
  }
  for (double& s : v.shares) s /= sum;
  v.repartition = v.imbalance > threshold && v.waited > cost;
  return v;
}

}  // namespace sable
