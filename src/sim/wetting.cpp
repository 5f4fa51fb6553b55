#include "sable/sim/wetting.hpp"

#include <cmath>
#include <string>

#include "sable/core/error.hpp"
#include "sable/core/exact_sum.hpp"
#include "sable/sim/pair_interaction.hpp"

namespace sable {

namespace {
// Volumes of bridges are ~1e-10 m³: scaled by 2^60 (exactly) before the fixed-point sum, whose
// resolution 2^-60 would otherwise be a part in 1e8 of them. Totals up to 64 m³.
constexpr int kWaterScale = 60;
}  // namespace

WaterBudget water_budget(const System& sys, const NeighborSearch& nb) {
  WaterBudget w;
  ExactSum sums[3];  // bridges, grains, created
  const auto& p = sys.particles;
  for (std::size_t i = 0; i < p.owned(); ++i) {
    sums[1].add(std::ldexp(p.water[i], kWaterScale));
    sums[2].add(std::ldexp(p.water_created[i], kWaterScale));
  }
  const PairList& list = nb.pairs();
  with_interaction(sys.laws, sys.dt, [&](const auto& law) {
    using Law = std::decay_t<decltype(law)>;
    if constexpr (Law::holds_water) {
      for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
        for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
          const double v = law.bridge_water(list.state(k));
          if (v > 0.0 && p.counts_pair(i, list.partner[k])) {
            sums[0].add(std::ldexp(v, kWaterScale));
            ++w.bridges;
          }
        }
    }
    return 0;
  });
  sys.comm.sum(std::span<ExactSum>(sums));
  w.bridges = sys.comm.sum(w.bridges);
  w.in_bridges = std::ldexp(sums[0].value(), -kWaterScale);
  w.on_grains = std::ldexp(sums[1].value(), -kWaterScale);
  w.created = std::ldexp(sums[2].value(), -kWaterScale);
  return w;
}

std::int64_t wet_contacts(System& sys, NeighborSearch& nb, double total_water, const std::string& where) {
  auto& p = sys.particles;
  PairList& list = nb.pairs();
  std::int64_t n = 0;
  with_interaction(sys.laws, sys.dt, [&](const auto& law) {
    using Law = std::decay_t<decltype(law)>;
    if constexpr (!Law::holds_water) {
      throw InputError(where + ": the cohesion law '" + sys.law_names.cohesion +
                       "' has no liquid bridges to hold water (allowed: capillary)");
    } else {
      auto touching = [&](std::uint32_t i, std::uint32_t j) {
        const double rs = p.radius[i] + p.radius[j];
        return norm2(p.position[i] - p.position[j]) < rs * rs;
      };
      for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
        for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k)
          if (touching(i, list.partner[k]) && p.counts_pair(i, list.partner[k])) ++n;
      n = sys.comm.sum(n);
      if (n == 0) throw InputError(where + ": the sample has no grain contacts to put water in");
      const double v = total_water / static_cast<double>(n);
      for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i) {
        for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
          const std::uint32_t j = list.partner[k];
          if (!touching(i, j)) continue;
          const auto& pair = law.cohesion.table(p.material[i], p.material[j]);
          if (!pair.from_grains)
            throw InputError(where + ": wetting needs interactions with bridge_water: grains (water conserved)");
          if (v > pair.volume)
            throw InputError(where + ": " + std::to_string(v) + " m3 per bridge (" + std::to_string(total_water) +
                             " m3 over " + std::to_string(n) + " contacts) exceeds bridge_volume " +
                             std::to_string(pair.volume) + " m3; allowed: raise bridge_volume or use less water");
          law.set_bridge_water(list.state(k), v);
        }
      }
      for (std::size_t i = 0; i < p.size(); ++i) p.water[i] = 0.0;
    }
    return 0;
  });
  return n;
}

}  // namespace sable
