// Grain-by-grain comparison of two snapshots (`sable compare A B`): for every saved particle
// field, the grains (matched by id) whose values differ in any bit, and the largest difference.
// The way to check that two runs (other rank or thread counts, a restart) gave the same bits.
#pragma once

#include <string>
#include <vector>

namespace sable {

struct FieldDifference {
  std::string field;
  std::size_t grains_differing = 0;
  double largest = 0.0;  // largest absolute difference of a component
};

struct SnapshotComparison {
  std::size_t grains = 0;
  bool same_grains = true;  // the same set of ids
  std::vector<FieldDifference> differences;  // fields with any difference
  bool identical() const { return same_grains && differences.empty(); }
};

SnapshotComparison compare_snapshots(const std::string& a, const std::string& b);

}  // namespace sable
