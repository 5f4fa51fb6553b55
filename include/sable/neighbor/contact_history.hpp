// Contact history that survives a neighbor rebuild (and, later, migration between ranks): the
// active entries of a list are stored under a key made of global ids, then copied into the new
// list's entries by key. Pair keys put the smaller id first; the state is stored as seen from
// that body, so a pair whose orientation changed gets its state flipped by the law.
#pragma once

#include <cstdint>
#include <vector>

namespace sable {

struct HistoryKey {
  std::int64_t a = 0, b = 0;
  friend auto operator<=>(const HistoryKey&, const HistoryKey&) = default;
};

class HistoryArchive {
 public:
  explicit HistoryArchive(int width = 0) : width_(width) {}
  int width() const { return width_; }
  // Entries must be added in ascending key order or sort() called before lookups.
  void add(const HistoryKey& key, const double* state);
  // Sorts by key and keeps one entry per key (copies of one contact from two ranks are the same bits).
  void sort();
  // Adds the entries of another archive of the same width (then sorted).
  void merge(const HistoryArchive& other);
  // The state stored under key, or nullptr.
  const double* find(const HistoryKey& key) const;
  std::size_t size() const { return keys_.size(); }
  const std::vector<HistoryKey>& keys() const { return keys_; }
  const std::vector<double>& states() const { return states_; }

 private:
  int width_;
  std::vector<HistoryKey> keys_;
  std::vector<double> states_;
};

bool is_active(const double* state, int width);

// The history of the grain–grain and the grain–wall lists, between two list builds.
struct HistoryArchives {
  HistoryArchive pairs = HistoryArchive(0);
  HistoryArchive walls = HistoryArchive(0);
};

}  // namespace sable
