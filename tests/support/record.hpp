// Measured figures of a validation test, kept in the test report (--gtest_output=json) so that
// scripts/validation_table.py can print them beside their closed forms (docs/validation.md).
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace sable::test {

inline void record(const std::string& quantity, double measured, double expected, const std::string& unit) {
  char m[32], e[32];
  std::snprintf(m, sizeof m, "%.12g", measured);
  std::snprintf(e, sizeof e, "%.12g", expected);
  ::testing::Test::RecordProperty("measured:" + quantity + " [" + unit + "]", m);
  ::testing::Test::RecordProperty("expected:" + quantity + " [" + unit + "]", e);
}

}  // namespace sable::test
