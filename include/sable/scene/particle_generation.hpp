// Placing grains: random sequential insertion without overlap inside a region, with diameters
// drawn from a seeded distribution, reproducible on every platform.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "sable/core/vec3.hpp"

namespace sable {

struct BoxRegion {
  Vec3 lo, hi;
};
// A cylinder along z: centre of the base, radius, height.
struct CylinderRegion {
  Vec3 base;
  double radius = 0.0;
  double height = 0.0;
};
using Region = std::variant<BoxRegion, CylinderRegion>;

struct SizeDistribution {
  // What is uniform over [min, max]: the number of grains per diameter interval, or their mass —
  // a straight grading curve (the cumulative mass passing rises linearly with the diameter), as in
  // the sieve curves of soil mechanics; by number density that is ∝ d⁻³, mostly small grains.
  enum class Weighting { number, mass };
  double min_diameter = 0.0;  // m
  double max_diameter = 0.0;  // m
  Weighting by = Weighting::number;
};

// The diameter at the quantile u ∈ [0, 1) of the number distribution (inverse transform).
double diameter_at(const SizeDistribution& sizes, double u);

struct PlacedSphere {
  Vec3 position;
  double radius;
};

// Throws InputError (with `where`) if fewer than `count` grains fit after `attempts` tries each.
std::vector<PlacedSphere> generate_spheres(const Region& region, const SizeDistribution& sizes, std::int64_t count,
                                           std::uint64_t seed, int attempts, const std::string& where);

double region_volume(const Region& region);

}  // namespace sable
