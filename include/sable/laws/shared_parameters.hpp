// Parameters several laws read: the restitution that sets every dashpot, the dashpot's clip, the
// Coulomb coefficient of every frictional law, and the force and range of COH2 and COH3.
#pragma once

#include "sable/laws/law_parameter.hpp"

namespace sable {

inline constexpr LawParameter kRestitutionParameter{
    "restitution", "normal coefficient of restitution e (sets the dashpot)", "–", "0.5", "(0, 1]",
    "– (the study gives none; 0.5 is the peer benchmark's value)", &PairProperties::restitution,
    Range{0.0, 1.0, true, false}};

inline constexpr LawParameter kLimitDampingParameter{
    "limit_damping", "clip the dashpot so the normal force never pulls", "–", "false", "bool",
    "exact e requires false (physics.md)", nullptr, {}, &PairProperties::limit_damping};

inline constexpr LawParameter kFrictionParameter{"friction", "Coulomb coefficient μ", "–", "0.3", "[0, ∞)",
                                                 "seed Table 1: 0.3 grain/grain, 0.15 grain/wall",
                                                 &PairProperties::friction, Range::non_negative()};

inline constexpr LawParameter kCohesionForceParameter{"cohesion_force", "F°_coh (COH2, COH3)", "N", "0", "[0, ∞)",
                                                      "calibrated from a COH1 run (seed §4)",
                                                      &PairProperties::cohesion_force, Range::non_negative()};

inline constexpr LawParameter kCohesionDistanceParameter{
    "cohesion_distance", "D°, formation and rupture distance (COH2, COH3)", "m", "0", "[0, ∞)", "as above",
    &PairProperties::cohesion_distance, Range::non_negative()};

}  // namespace sable
