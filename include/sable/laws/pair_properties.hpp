// Everything a scene may say about the interaction of two materials, before any law reads it.
// Each law builds its own compact per-pair parameters from this record (Law::Pair::from).
#pragma once

#include <cstddef>
#include <vector>

#include "sable/particles/material.hpp"

namespace sable {

struct PairProperties {
  // From the two materials.
  double effective_young = 0.0;  // E* = [(1−ν1²)/Y1 + (1−ν2²)/Y2]⁻¹ (Pa)
  double effective_shear = 0.0;  // G* = [(2−ν1)/G1 + (2−ν2)/G2]⁻¹ (Pa), Mindlin
  // From the scene's pair entry (defaults: docs/scene-reference.md).
  double friction = 0.3;               // μ, seed Table 1 grain/grain
  double restitution = 0.5;            // e, normal coefficient of restitution
  double normal_stiffness = 1e6;       // K_n (N/m), CTC2, seed Table 1
  double tangential_viscosity = 0.6e6; // K_t (N s/m), seed eq. 7 and Table 1
  double tangential_stiffness_ratio = 2.0 / 7.0;  // k_t / k_n for Cundall–Strack with CTC2
  bool limit_damping = false;          // clip the dashpot so the normal force never attracts
  // Capillary bridge (COH1).
  double surface_tension = 0.073;      // γ (N/m), water at 20 °C
  double contact_angle = 0.0;          // θ (rad), clean glass
  double bridge_volume = 0.0;          // V of a newly formed bridge (m³); with water from the grains, the largest
  bool bridge_water_from_grains = false;  // new bridges take the water their grains hold (conserved)
  // Linear (COH2) and constant (COH3) cohesion.
  double cohesion_force = 0.0;         // F°_coh (N)
  double cohesion_distance = 0.0;      // D° (m), formation and rupture distance
};

PairProperties material_pair(const Material& a, const Material& b);

// A symmetric table of per-pair values indexed by two material indices.
template <class T>
class PairTable {
 public:
  PairTable() = default;
  PairTable(std::size_t n_materials, std::vector<T> values) : n_(n_materials), v_(std::move(values)) {}
  const T& operator()(int a, int b) const { return v_[static_cast<std::size_t>(a) * n_ + static_cast<std::size_t>(b)]; }
  std::size_t materials() const { return n_; }
  const std::vector<T>& values() const { return v_; }

  template <class F>
  static PairTable build(const PairTable<PairProperties>& props, F&& make) {
    std::vector<T> v;
    v.reserve(props.values().size());
    for (const auto& p : props.values()) v.push_back(make(p));
    return PairTable(props.materials(), std::move(v));
  }

 private:
  std::size_t n_ = 0;
  std::vector<T> v_;
};

}  // namespace sable
