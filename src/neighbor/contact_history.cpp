#include "sable/neighbor/contact_history.hpp"

#include <algorithm>
#include <numeric>

namespace sable {

void HistoryArchive::add(const HistoryKey& key, const double* state) {
  keys_.push_back(key);
  states_.insert(states_.end(), state, state + width_);
}

void HistoryArchive::sort() {
  std::vector<std::size_t> idx(keys_.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(), [this](std::size_t a, std::size_t b) { return keys_[a] < keys_[b]; });
  std::vector<HistoryKey> k;
  std::vector<double> s;
  k.reserve(keys_.size());
  s.reserve(states_.size());
  const auto w = static_cast<std::size_t>(width_);
  for (const std::size_t from : idx) {
    if (!k.empty() && k.back() == keys_[from]) continue;
    k.push_back(keys_[from]);
    s.insert(s.end(), states_.begin() + static_cast<long>(from * w), states_.begin() + static_cast<long>((from + 1) * w));
  }
  keys_ = std::move(k);
  states_ = std::move(s);
}

void HistoryArchive::merge(const HistoryArchive& other) {
  if (other.size() == 0) return;
  keys_.insert(keys_.end(), other.keys_.begin(), other.keys_.end());
  states_.insert(states_.end(), other.states_.begin(), other.states_.end());
  sort();
}

const double* HistoryArchive::find(const HistoryKey& key) const {
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  if (it == keys_.end() || !(*it == key)) return nullptr;
  return states_.data() + static_cast<std::size_t>(it - keys_.begin()) * static_cast<std::size_t>(width_);
}

bool is_active(const double* state, int width) {
  for (int k = 0; k < width; ++k)
    if (state[k] != 0.0) return true;
  return false;
}

}  // namespace sable
