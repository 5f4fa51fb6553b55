// The contact network of grain–grain contacts: the fabric tensor F = ⟨n ⊗ n⟩ (Satake 1982),
// the mean normal force of the whole network and of its strong part (contacts carrying more than
// the mean, Radjai et al. 1998), and the liquid bridges. Sums are exact, so the figures are the
// same bits for any thread or rank count.
#pragma once

#include <array>
#include <cstdint>

#include "sable/core/vec3.hpp"
#include "sable/sim/neighbor_search.hpp"
#include "sable/sim/system.hpp"

namespace sable {

using Tensor3 = std::array<std::array<double, 3>, 3>;

struct NetworkStats {
  std::int64_t contacts = 0;          // touching grain pairs
  std::int64_t strong_contacts = 0;   // of which carry more than the mean normal force
  std::int64_t bridges = 0;           // grain pairs held by cohesion (touching or not)
  Tensor3 fabric{};                   // ⟨n ⊗ n⟩ over touching grain pairs; trace 1
  double mean_normal_force = 0.0;         // N, over touching pairs (compression > 0)
  double strong_mean_normal_force = 0.0;  // N, over the strong contacts
  double max_normal_force = 0.0;          // N
  double max_cohesion_force = 0.0;        // N
};

NetworkStats network_stats(const System& sys, const NeighborSearch& nb);

// The fabric built from a list of unit normals (the same definition; for tests and tools).
Tensor3 fabric_of(const std::vector<Vec3>& normals);

// Inclination (degrees, in [0, 180)) of the major principal direction of F within the plane
// spanned by the orthonormal e1 (0°) and e2 (90°): the direction that maximises d·F·d there.
double major_direction_inclination(const Tensor3& F, const Vec3& e1, const Vec3& e2);

// Difference of the two principal values of F within that plane: 0 for an isotropic set, where
// the major direction is not defined; the inclination means little when this is small.
double in_plane_anisotropy(const Tensor3& F, const Vec3& e1, const Vec3& e2);

// The principal values of a symmetric tensor, largest first, and their unit directions (each
// with its largest component positive, so that a direction has one sign): the fabric's principal
// values in 3D, where the in-plane figures above see only the shear plane. Eigen's self-adjoint
// solver (Jacobi-free: tridiagonalisation and QR); a non-symmetric input is read by its lower half.
struct PrincipalAxes {
  std::array<double, 3> values{};
  std::array<Vec3, 3> directions{};
};
PrincipalAxes principal_axes(const Tensor3& t);

}  // namespace sable
