// Velocity Verlet in kick–drift–kick form, for translation and rotation of spheres (no gyroscopic
// term for a sphere). Velocity-dependent forces (dashpots, friction) see the half-step velocity,
// as in LAMMPS' fix nve/sphere. Second order for smooth forces.
#pragma once

#include "sable/sim/system.hpp"

namespace sable {

// v += h F/m and ω += h T/I for every owned grain; walls under load control likewise.
void kick(System& sys, double h);
// kick(h), then x += dt v for grains, in one pass over them; walls follow their prescribed velocity
// (at mid-step) or their own velocity. Returns the largest |x − x_at_build|² of the owned grains
// (m²), which the neighbor search's rebuild check reads: the same pass, not another over them.
double kick_drift(System& sys, double h, double dt, double stage_time);
// The second half of the walls' work over the step, with the forces of the new positions.
void wall_work_after_forces(System& sys, double dt);

}  // namespace sable
