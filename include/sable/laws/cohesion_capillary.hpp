// COH1: capillary bridge after Soulié et al. (2006), seed eq. 4, with the coefficients as YADE
// implements them (pkg/dem/ViscoelasticCapillarPM.cpp, Soulie_f; physics.md):
//   F = π γ √(R1 R2) [C + exp(A D/R2 + B)],  R2 the larger radius, D ≥ 0 the gap,
//   A = −1.1 (V/R2³)^−0.53,
//   B = (−0.148 ln(V/R2³) − 0.96) θ² − 0.0082 ln(V/R2³) + 0.48,
//   C = 0.0018 ln(V/R2³) + 0.078.
// A bridge forms at contact and lives until the gap exceeds the rupture distance of Lian et al.
// (1993), D_rupt = (1 + θ/2) V^{1/3}; in contact the force is held at F(D = 0) (seed §3.2).
// State: the bridge's water volume V (m³); 0 means no bridge.
// Water: either every new bridge holds `bridge_volume` (water not tracked), or (water from the
// grains) a new bridge takes the water its two grains offer, at most `bridge_volume`, and a broken
// bridge gives its water back to them; the force loop moves that water (sim/pair_interaction.hpp).
#pragma once

#include <array>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "sable/core/step_fields.hpp"
#include "sable/laws/contact_geometry.hpp"
#include "sable/laws/pair_properties.hpp"
#include "sable/laws/shared_parameters.hpp"

namespace sable {

struct CapillaryBridge {
  static constexpr const char* name = "capillary";
  static constexpr std::array parameters{
      LawParameter{"surface_tension", "γ of the liquid (COH1)", "N/m", "0.073", "(0, ∞)", "water at 20 °C",
                   &PairProperties::surface_tension, Range::positive()},
      LawParameter{"contact_angle", "θ (COH1)", "rad", "0", "[0, π/2]", "clean glass", &PairProperties::contact_angle,
                   Range{0.0, std::numbers::pi / 2, false, false}},
      LawParameter{"bridge_volume",
                   "water volume V of a bridge formed at contact (COH1); with `bridge_water: grains` the largest bridge",
                   "m³", "0", "[0, ∞)", "≈ 2.8e-10 for 3 ml over the study's sample (physics.md)",
                   &PairProperties::bridge_volume, Range::non_negative()},
      LawParameter{"bridge_water",
                   "`fixed`: every new bridge holds `bridge_volume`, water not tracked; `grains`: a new bridge takes the "
                   "water its grains hold (w_i/z_i from each), at most `bridge_volume`, and gives it back when it breaks "
                   "(docs/physics.md, \"Water\")",
                   "–", "`fixed`", "fixed, grains", "a choice: seed §2.2 gives no rule", nullptr, {},
                   &PairProperties::bridge_water_from_grains, "fixed", "grains"}};
  static constexpr int state_size = 1;
  // A new bridge takes the water each grain offers: its free water shared among its contacts.
  static constexpr FieldSet partner_fields{StepField::water, StepField::contact_count};

  struct Pair {
    double gamma = 0.0;   // N/m
    double theta = 0.0;   // rad
    double volume = 0.0;  // m³, water of a newly formed bridge; the largest one with water from the grains
    bool from_grains = false;
    static Pair from(const PairProperties& p) {
      return {p.surface_tension, p.contact_angle, p.bridge_volume, p.bridge_water_from_grains};
    }
  };

  // The water a bridge holds (m³), read and set by the water bookkeeping.
  static double bridge_water(const double* state) { return state[0]; }
  static void set_bridge_water(double* state, double v) { state[0] = v; }

  static double rupture_distance(double volume, double theta) {
    return (1.0 + 0.5 * theta) * std::cbrt(volume);
  }
  static double range(const Pair& p) { return rupture_distance(p.volume, p.theta); }

  // The Soulié force magnitude (attractive, N) of a bridge of volume V at gap D (D < 0 → D = 0).
  static double soulie_force(double gamma, double theta, double volume, double r_small, double r_large,
                             double gap) {
    const double d = gap > 0.0 ? gap : 0.0;
    const double lv = std::log(volume / (r_large * r_large * r_large));
    const double a = -1.1 * std::pow(volume / (r_large * r_large * r_large), -0.53);
    const double b = (-0.148 * lv - 0.96) * theta * theta - 0.0082 * lv + 0.48;
    const double c = 0.0018 * lv + 0.078;
    return std::numbers::pi * gamma * std::sqrt(r_small * r_large) * (c + std::exp(a * d / r_large + b));
  }

  // Updates the bridge (formation at contact, rupture beyond D_rupt) and returns its attraction.
  static double force(const Pair& p, const ContactGeometry& g, double* state) {
    double& volume = state[0];
    if (volume == 0.0) {
      if (g.gap > 0.0) return 0.0;  // forms at contact, D ≤ 0
      const double v = p.from_grains ? std::min(g.water_offered, p.volume) : p.volume;
      if (!(v > 0.0)) return 0.0;  // no water, no bridge
      volume = v;
    } else if (g.gap > rupture_distance(volume, p.theta)) {
      volume = 0.0;
      return 0.0;
    }
    return soulie_force(p.gamma, p.theta, volume, g.r_small, g.r_large, g.gap);
  }
  static void flip(double*) {}
};

}  // namespace sable
