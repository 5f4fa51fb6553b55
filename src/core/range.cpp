#include "sable/core/range.hpp"

#include <cmath>
#include <sstream>

namespace sable {

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;  // a scene's numbers are finite, whatever the range's ends
  const bool lo_ok = lo_open ? v > lo : v >= lo;
  const bool hi_ok = hi_open ? v < hi : v <= hi;
  return lo_ok && hi_ok;
}

std::string Range::describe() const {
  std::ostringstream s;
  s.precision(6);
  const bool lo_end = std::isfinite(lo), hi_end = std::isfinite(hi);
  if (!lo_end && !hi_end) {
    s << "finite";
  } else if (!hi_end) {
    s << "finite " << (lo_open ? "> " : ">= ") << lo;
  } else if (!lo_end) {
    s << "finite " << (hi_open ? "< " : "<= ") << hi;
  } else {
    s << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  }
  return s.str();
}

}  // namespace sable
