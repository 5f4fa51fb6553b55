#include "sable/sim/fabric.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Eigenvalues>

#include "sable/core/exact_sum.hpp"
#include "sable/sim/contact_probe.hpp"

namespace sable {

namespace {

struct FabricSum {
  ExactSum c[3][3];
  void add(const Vec3& n) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) c[a][b].add(n[a] * n[b]);
  }
  Tensor3 mean(std::int64_t count) const {
    Tensor3 f{};
    if (count == 0) return f;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) f[a][b] = c[a][b].value() / static_cast<double>(count);
    return f;
  }
};

double quadratic(const Tensor3& F, const Vec3& u, const Vec3& v) {
  double s = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) s += u[a] * F[a][b] * v[b];
  return s;
}

}  // namespace

Tensor3 fabric_of(const std::vector<Vec3>& normals) {
  FabricSum s;
  for (const auto& n : normals) s.add(n);
  return s.mean(static_cast<std::int64_t>(normals.size()));
}

double major_direction_inclination(const Tensor3& F, const Vec3& e1, const Vec3& e2) {
  const double f11 = quadratic(F, e1, e1), f22 = quadratic(F, e2, e2), f12 = quadratic(F, e1, e2);
  double deg = 0.5 * std::atan2(2.0 * f12, f11 - f22) * 180.0 / std::numbers::pi;
  if (deg < 0.0) deg += 180.0;
  return deg >= 180.0 ? deg - 180.0 : deg;
}

PrincipalAxes principal_axes(const Tensor3& t) {
  Eigen::Matrix3d m;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m(a, b) = t[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(m);  // ascending values
  PrincipalAxes out;
  for (int k = 0; k < 3; ++k) {
    const int from = 2 - k;
    Eigen::Vector3d v = solver.eigenvectors().col(from);
    Eigen::Index largest = 0;
    v.cwiseAbs().maxCoeff(&largest);
    if (v(largest) < 0.0) v = -v;
    out.values[static_cast<std::size_t>(k)] = solver.eigenvalues()(from);
    out.directions[static_cast<std::size_t>(k)] = {v(0), v(1), v(2)};
  }
  return out;
}

double in_plane_anisotropy(const Tensor3& F, const Vec3& e1, const Vec3& e2) {
  const double f11 = quadratic(F, e1, e1), f22 = quadratic(F, e2, e2), f12 = quadratic(F, e1, e2);
  return std::sqrt((f11 - f22) * (f11 - f22) + 4.0 * f12 * f12);
}

NetworkStats network_stats(const System& sys, const NeighborSearch& nb) {
  NetworkStats s;
  FabricSum fabric;
  ExactSum fn_sum;
  for_each_contact(sys, nb, [&](const ContactView& v) {
    if (v.is_wall) return;
    const PairOutcome& o = *v.outcome;
    if (o.cohesion > 0.0) {
      ++s.bridges;
      s.max_cohesion_force = std::max(s.max_cohesion_force, o.cohesion);
    }
    if (!o.g.touching()) return;
    ++s.contacts;
    fabric.add(o.g.normal);
    fn_sum.add(o.normal_force());
    s.max_normal_force = std::max(s.max_normal_force, o.normal_force());
  });
  // Over all ranks (each pair counted once, by the rank owning its grain of smaller id).
  const Comm& comm = sys.comm;
  std::vector<ExactSum> sums;
  for (auto& row : fabric.c)
    for (auto& e : row) sums.push_back(e);
  sums.push_back(fn_sum);
  comm.sum(std::span<ExactSum>(sums));
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) fabric.c[a][b] = sums[static_cast<std::size_t>(3 * a + b)];
  fn_sum = sums.back();
  s.contacts = comm.sum(s.contacts);
  s.bridges = comm.sum(s.bridges);
  s.max_cohesion_force = comm.max(s.max_cohesion_force);
  s.max_normal_force = comm.max(s.max_normal_force);
  s.fabric = fabric.mean(s.contacts);
  if (s.contacts == 0) return s;
  s.mean_normal_force = fn_sum.value() / static_cast<double>(s.contacts);
  ExactSum strong_sum;
  for_each_contact(sys, nb, [&](const ContactView& v) {
    if (v.is_wall || !v.outcome->g.touching()) return;
    const double fn = v.outcome->normal_force();
    if (fn > s.mean_normal_force) {
      ++s.strong_contacts;
      strong_sum.add(fn);
    }
  });
  ExactSum strong[] = {strong_sum};
  comm.sum(std::span<ExactSum>(strong));
  strong_sum = strong[0];
  s.strong_contacts = comm.sum(s.strong_contacts);
  if (s.strong_contacts > 0) s.strong_mean_normal_force = strong_sum.value() / static_cast<double>(s.strong_contacts);
  return s;
}

}  // namespace sable
