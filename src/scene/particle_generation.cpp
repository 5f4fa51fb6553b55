#include "sable/scene/particle_generation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "sable/core/error.hpp"
#include "sable/core/random.hpp"

namespace sable {

double region_volume(const Region& region) {
  if (const auto* b = std::get_if<BoxRegion>(&region)) {
    const Vec3 l = b->hi - b->lo;
    return l.x * l.y * l.z;
  }
  const auto& c = std::get<CylinderRegion>(region);
  return std::numbers::pi * c.radius * c.radius * c.height;
}

namespace {

// The quantile u of the number distribution in [a, b] uniform by mass: number density ∝ d⁻³,
// F(d) = (a⁻² − d⁻²) / (a⁻² − b⁻²).
double uniform_by_mass_at(double a, double b, double u) {
  const double ia2 = 1.0 / (a * a), ib2 = 1.0 / (b * b);
  return std::min(b, 1.0 / std::sqrt(ia2 - u * (ia2 - ib2)));
}

}  // namespace

double diameter_at(const SizeDistribution& sizes, double u) {
  const auto& c = sizes.passing;
  if (c.size() >= 2) {
    // Stretch k holds mass ΔP_k uniform over [d_k, d_k+1], so ΔP_k/Δd_k (d_k⁻² − d_k+1⁻²)/2 grains
    // in proportion: pick the stretch by that share, then invert within it.
    double total = 0.0;
    for (std::size_t k = 0; k + 1 < c.size(); ++k) {
      const double a = c[k].first, b = c[k + 1].first;
      total += (c[k + 1].second - c[k].second) / (b - a) * (1.0 / (a * a) - 1.0 / (b * b));
    }
    double below = 0.0;
    for (std::size_t k = 0; k + 1 < c.size(); ++k) {
      const double a = c[k].first, b = c[k + 1].first;
      const double share = (c[k + 1].second - c[k].second) / (b - a) * (1.0 / (a * a) - 1.0 / (b * b)) / total;
      if (share > 0.0 && (u < below + share || k + 2 == c.size()))
        return uniform_by_mass_at(a, b, std::clamp((u - below) / share, 0.0, 1.0));
      below += share;
    }
    return c.back().first;
  }
  const double a = sizes.min_diameter, b = sizes.max_diameter;
  if (sizes.by == SizeDistribution::Weighting::number || !(b > a)) return a + u * (b - a);
  return uniform_by_mass_at(a, b, u);
}

double mean_cube_diameter(const SizeDistribution& sizes) {
  constexpr int kPoints = 4096;  // midpoints of the quantiles: well under 0.1 % for any curve
  double sum = 0.0;
  for (int k = 0; k < kPoints; ++k) {
    const double d = diameter_at(sizes, (k + 0.5) / kPoints);
    sum += d * d * d;
  }
  return sum / kPoints;
}

namespace {

// A uniform point in the region shrunk by r (so the sphere fits), or false if it cannot fit.
bool sample(const Region& region, double r, RandomStream& rng, Vec3& x) {
  if (const auto* b = std::get_if<BoxRegion>(&region)) {
    const Vec3 lo = b->lo + Vec3{r, r, r}, hi = b->hi - Vec3{r, r, r};
    if (lo.x > hi.x || lo.y > hi.y || lo.z > hi.z) return false;
    x = {rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y), rng.uniform(lo.z, hi.z)};
    return true;
  }
  const auto& c = std::get<CylinderRegion>(region);
  const double rr = c.radius - r;
  if (rr < 0.0 || c.height < 2.0 * r) return false;
  // Rejection sampling in the square keeps the stream simple and uniform in the disc.
  for (;;) {
    const double u = rng.uniform(-rr, rr), v = rng.uniform(-rr, rr);
    if (u * u + v * v <= rr * rr) {
      x = {c.base.x + u, c.base.y + v, c.base.z + rng.uniform(r, c.height - r)};
      return true;
    }
  }
}

struct HashGrid {
  double h;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
  static std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
    return (i & 0x1FFFFF) | ((j & 0x1FFFFF) << 21) | ((k & 0x1FFFFF) << 42);
  }
  // Clamped to ±2^40 cells: a region of absurd size (its grains are refused later as outside the
  // domain) must not overflow the integer conversion; clamped cells only share a bucket.
  static std::int64_t cell(double v) {
    constexpr double kMost = 1099511627776.0;  // 2^40
    return static_cast<std::int64_t>(std::clamp(std::floor(v), -kMost, kMost));
  }
  std::array<std::int64_t, 3> at(const Vec3& x) const { return {cell(x.x / h), cell(x.y / h), cell(x.z / h)}; }
};

}  // namespace

std::vector<PlacedSphere> generate_spheres(const Region& region, const SizeDistribution& sizes, std::int64_t count,
                                           std::uint64_t seed, int attempts, const std::string& where) {
  // Before anything is allocated: no placement puts more grains than random close packing (solid
  // fraction 0.64) of the smallest size holds in the region; a count beyond that would only fill
  // memory and the attempts.
  const double r_min = 0.5 * sizes.min_diameter;
  const double most = 0.64 * region_volume(region) / (4.0 / 3.0 * std::numbers::pi * r_min * r_min * r_min);
  if (static_cast<double>(count) > most) {
    std::ostringstream m;
    m.precision(3);
    m << where << ": " << count << " grains of diameter at least " << sizes.min_diameter << " m do not fit in the region"
      << " (at most " << most << " at random close packing, solid fraction 0.64; random insertion stops near 0.3)";
    throw InputError(m.str());
  }
  RandomStream rng(seed);
  std::vector<double> radii(static_cast<std::size_t>(count));
  for (auto& r : radii) r = 0.5 * diameter_at(sizes, rng.uniform());
  // Largest first: small grains fill the gaps the large ones leave.
  std::vector<std::size_t> order(radii.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });

  HashGrid grid{sizes.max_diameter > 0.0 ? sizes.max_diameter : 1.0, {}};
  std::vector<PlacedSphere> placed;
  placed.reserve(radii.size());
  std::vector<PlacedSphere> result(radii.size());
  for (std::size_t n = 0; n < order.size(); ++n) {
    const double r = radii[order[n]];
    bool ok = false;
    for (int a = 0; a < attempts && !ok; ++a) {
      Vec3 x;
      if (!sample(region, r, rng, x)) break;
      const auto c = grid.at(x);
      ok = true;
      for (std::int64_t di = -1; di <= 1 && ok; ++di)
        for (std::int64_t dj = -1; dj <= 1 && ok; ++dj)
          for (std::int64_t dk = -1; dk <= 1 && ok; ++dk) {
            const auto it = grid.cells.find(HashGrid::key(c[0] + di, c[1] + dj, c[2] + dk));
            if (it == grid.cells.end()) continue;
            for (const auto q : it->second) {
              const double s = placed[q].radius + r;
              if (norm2(placed[q].position - x) < s * s) {
                ok = false;
                break;
              }
            }
          }
      if (ok) {
        grid.cells[HashGrid::key(c[0], c[1], c[2])].push_back(static_cast<std::uint32_t>(placed.size()));
        placed.push_back({x, r});
        result[order[n]] = {x, r};
      }
    }
    if (!ok) {
      double vol = 0.0;
      for (const auto& s : placed) vol += 4.0 / 3.0 * std::numbers::pi * s.radius * s.radius * s.radius;
      std::ostringstream m;
      m.precision(3);
      m << where << ": could place only " << placed.size() << " of " << count << " grains without overlap in the region"
        << " (solid fraction reached " << vol / region_volume(region)
        << "); enlarge the region or lower the count (random insertion stops near 0.3)";
      throw InputError(m.str());
    }
  }
  return result;
}

}  // namespace sable
