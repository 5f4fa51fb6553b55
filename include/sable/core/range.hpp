// An allowed interval for a number, open or closed at each end: what a scene key accepts (the
// scene reader refuses the rest, naming the range) and what a law's parameter schema declares.
#pragma once

#include <limits>
#include <string>

namespace sable {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  static constexpr Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
  static constexpr Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
  static constexpr Range any() { return {}; }
  // Finite values only, whatever the ends.
  bool contains(double v) const;
  // "(0, 1]", "finite > 0", "finite".
  std::string describe() const;
  bool operator==(const Range&) const = default;
};

}  // namespace sable
