// Placing grains: random sequential insertion without overlap inside a region, with diameters
// drawn from a seeded distribution, reproducible on every platform.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <utility>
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
  // A sieve curve instead: (diameter in m, mass fraction passing) points, the diameters rising and
  // the fractions from 0 at the first to 1 at the last, the mass fraction linear in d between
  // them (each stretch uniform by mass, as `by: mass` over the whole range). min and max are its
  // ends.
  std::vector<std::pair<double, double>> passing = {};
};

// The diameter at the quantile u ∈ [0, 1) of the number distribution (inverse transform).
double diameter_at(const SizeDistribution& sizes, double u);
// The mean of d³ over the number distribution (m³): the mean grain volume is π/6 of it.
double mean_cube_diameter(const SizeDistribution& sizes);

struct PlacedSphere {
  Vec3 position;
  double radius;
};

// Throws InputError (with `where`) if fewer than `count` grains fit after `attempts` tries each.
std::vector<PlacedSphere> generate_spheres(const Region& region, const SizeDistribution& sizes, std::int64_t count,
                                           std::uint64_t seed, int attempts, const std::string& where);

double region_volume(const Region& region);

}  // namespace sable
