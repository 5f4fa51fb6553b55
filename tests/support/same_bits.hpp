// Bit-for-bit equality of two arrays of plain values (doubles compared as bytes: −0 ≠ +0, and a
// NaN equals the same NaN), for the tests that guard determinism.
#pragma once

#include <cstring>
#include <vector>

namespace sable::test {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace sable::test
