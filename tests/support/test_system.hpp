// Small systems built in code for tests: materials, laws and grains without a scene file.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sable/core/random.hpp"
#include "sable/sim/simulation.hpp"
#include "sable/sim/system.hpp"

namespace sable::test {

struct SystemBuilder {
  System sys;
  std::vector<PairProperties> props;

  SystemBuilder(const std::vector<Material>& materials, const std::string& normal, const std::string& tangential,
                const std::string& cohesion) {
    sys.materials = materials;
    for (const auto& a : materials)
      for (const auto& b : materials) props.push_back(material_pair(a, b));
    sys.law_names = {normal, tangential, cohesion};
    sys.gravity = {};
    sys.domain_lo = {-1, -1, -1};
    sys.domain_hi = {1, 1, 1};
    sys.dt = 1e-6;
  }
  // Sets a pair property for every material pair.
  template <class F>
  SystemBuilder& all_pairs(F&& f) {
    for (auto& p : props) f(p);
    return *this;
  }
  SystemBuilder& grain(int mat, double r, const Vec3& x, const Vec3& v = {}, const Vec3& w = {}) {
    sys.particles.add(static_cast<std::int64_t>(sys.particles.size()), mat, r,
                      sys.materials[static_cast<std::size_t>(mat)].density, x, v, w);
    return *this;
  }
  SystemBuilder& wall(const std::string& name, const WallShape& shape, int mat) {
    Wall w;
    w.name = name;
    w.shape = shape;
    w.material = mat;
    sys.walls.push_back(w);
    return *this;
  }
  // A gas of n[0] × n[1] × n[2] grains of radius r on a lattice in [0, L]³: grain (i, j, k) at
  // ((i + 0.6) L / spacing[0], ...), with velocities uniform in [−v, v] per axis drawn from rng
  // in that order (x fastest of the three draws, k the innermost loop).
  SystemBuilder& lattice_gas(int mat, double r, double L, const std::array<int, 3>& n,
                             const std::array<double, 3>& spacing, double v, RandomStream& rng) {
    for (int i = 0; i < n[0]; ++i)
      for (int j = 0; j < n[1]; ++j)
        for (int k = 0; k < n[2]; ++k)
          grain(mat, r, {(i + 0.6) * L / spacing[0], (j + 0.6) * L / spacing[1], (k + 0.6) * L / spacing[2]},
                {rng.uniform(-v, v), rng.uniform(-v, v), rng.uniform(-v, v)});
    return *this;
  }
  // The six faces of the cube [0, L]³, grains inside.
  SystemBuilder& cube_walls(double L, int mat) {
    wall("x0", Plane{{0, 0, 0}, {1, 0, 0}}, mat).wall("x1", Plane{{L, 0, 0}, {-1, 0, 0}}, mat);
    wall("y0", Plane{{0, 0, 0}, {0, 1, 0}}, mat).wall("y1", Plane{{0, L, 0}, {0, -1, 0}}, mat);
    wall("z0", Plane{{0, 0, 0}, {0, 0, 1}}, mat).wall("z1", Plane{{0, 0, L}, {0, 0, -1}}, mat);
    sys.domain_lo = {-0.001, -0.001, -0.001};
    sys.domain_hi = {L + 0.001, L + 0.001, L + 0.001};
    return *this;
  }
  System build() {
    sys.pair_properties = PairTable<PairProperties>(sys.materials.size(), props);
    sys.rebind_laws();
    return sys;
  }
};

inline Material glass() { return {"glass", 2546.0, 62e9, 0.25}; }   // seed Table 1
inline Material steel() { return {"steel", 7800.0, 200e9, 0.3}; }   // seed Table 1

// 2548 glass grains of radius 1 mm (above the threaded loops' threshold) on a 14 × 14 × 13 cubic
// lattice, each overlapping its neighbours by 2 µm, moving at up to 0.03 m/s and spinning in a
// fixed pattern, in the box of the lattice's six faces, under gravity: Hertz with tangential
// springs, μ = 0.3, dt = 0.2 µs.
inline System jostled_box() {
  constexpr int kSide = 14, kLayers = 13;
  constexpr double R = 1e-3, spacing = 2 * R - 2e-6;
  SystemBuilder b({glass()}, "hertz", "spring", "none");
  b.all_pairs([](PairProperties& p) { p.friction = 0.3; });
  int k = 0;
  for (int z = 0; z < kLayers; ++z)
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x, ++k) {
        const double u = 0.03 * ((k * 37) % 11 - 5) / 5.0, w = 0.03 * ((k * 53) % 7 - 3) / 3.0;  // ±0.03 m/s
        b.grain(0, R, {(x + 0.5) * spacing, (y + 0.5) * spacing, (z + 0.5) * spacing}, {u, w, -u}, {0.0, 1000.0 * w, 0.0});
      }
  b.cube_walls(kSide * spacing, 0);
  System sys = b.build();
  sys.gravity = {0, 0, -9.81};
  sys.dt = 2e-7;
  return sys;
}

// Index of the grain with global id gid (grains are reordered by the neighbor search).
inline std::size_t index_of(const System& sys, std::int64_t gid) {
  for (std::size_t i = 0; i < sys.particles.size(); ++i)
    if (sys.particles.id[i] == gid) return i;
  return sys.particles.size();
}

}  // namespace sable::test
