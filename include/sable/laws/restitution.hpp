// Dashpot damping ratio from a coefficient of restitution.
#pragma once

#include <cmath>
#include <numbers>

namespace sable {

// Linear spring–dashpot: e = exp(−πζ/√(1−ζ²)) ⇔ ζ = −ln e / √(π² + ln² e)
// (physics.md "Linear spring"; exact when the dashpot may pull, i.e. without clipping at F = 0).
inline double damping_ratio_from_restitution(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

// Linear spring–dashpot: e from ζ, the inverse of the above.
inline double restitution_from_damping_ratio(double zeta) {
  return std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
}

}  // namespace sable
