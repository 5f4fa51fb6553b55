#include "sable/io/phase_spread.hpp"

#include <array>
#include <span>

namespace sable {

PhaseSpread phase_spread(const Comm& comm, const PhaseTimer& mine) {
  constexpr auto n = static_cast<std::size_t>(Phase::count);
  std::array<double, n> least{}, sum{}, most{};
  for (std::size_t k = 0; k < n; ++k) least[k] = sum[k] = most[k] = mine.seconds(static_cast<Phase>(k));
  comm.min(std::span<double>(least));
  comm.sum(std::span<double>(sum));
  comm.max(std::span<double>(most));
  PhaseSpread s;
  s.ranks = comm.size();
  for (std::size_t k = 0; k < n; ++k) {
    const auto p = static_cast<Phase>(k);
    s.least.set_seconds(p, least[k]);
    s.mean.set_seconds(p, sum[k] / s.ranks);
    s.most.set_seconds(p, most[k]);
  }
  return s;
}

}  // namespace sable
