// Water of a wet sample (pendular state): the water in liquid bridges and the water the grains
// hold, and the wetting of a sample, which puts a given total volume into bridges at its contacts.
#pragma once

#include <cstdint>

#include "sable/sim/neighbor_search.hpp"
#include "sable/sim/system.hpp"

namespace sable {

struct WaterBudget {
  double in_bridges = 0.0;  // m³
  double on_grains = 0.0;   // m³, free water held by the grains
  double created = 0.0;     // m³, asked of grains beyond what they held (ParticleStore::water_created)
  std::int64_t bridges = 0;
  double total() const { return in_bridges + on_grains - created; }
};

// Exact sums over threads and ranks, the same bits for any count of either. Zero for laws whose bridges hold no water.
WaterBudget water_budget(const System& sys, const NeighborSearch& nb);

// Puts `total_water` (m³) into liquid bridges, the same volume at every touching grain pair, and
// takes all free water off the grains: the uniform distribution over the contacts of a sample at
// rest (docs/physics.md, "Water"). Returns the number of bridges. InputError (naming `where`) if
// the cohesion law holds no water, the pairs do not take their water from the grains, there are no
// contacts, or the volume per bridge exceeds bridge_volume (the largest bridge the lists allow for).
std::int64_t wet_contacts(System& sys, NeighborSearch& nb, double total_water, const std::string& where);

}  // namespace sable
