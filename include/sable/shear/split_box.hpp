// Casagrande's cylindrical split box (seed §2, Figure 1): a bottom plate and a lower ring that
// translate together along x, an upper ring held fixed, and a lid that carries the normal load.
// The box only builds walls and reads them; the driver (direct_shear.hpp) moves them.
#pragma once

#include <cstddef>

#include "sable/sim/system.hpp"

namespace sable {

struct SplitBoxSpec {
  double diameter = 0.060;        // m, inner; the study does not give it (physics.md: 60 mm)
  double height = 0.110;          // m, ring height above the bottom plate (room for the loose gas)
  double ring_thickness = 0.010;  // m; more than the shear displacement, so no grain slips past a ring
  double split_gap = 0.3e-3;      // m, between the rings once split; a tenth of a bead (a choice)
  int material = 0;               // wall material
};

// Indices of the box's walls in System::walls.
struct SplitBox {
  std::size_t bottom = 0, lower_ring = 0, upper_ring = 0, lid = 0;
  double radius = 0.0;   // m
  double height = 0.0;   // m
  double split_gap = 0.0;  // m

  double section() const;  // m², nominal section S = π R²
};

// Adds the four walls (named bottom, lower_ring, upper_ring, lid) with the lid at height lid_z.
// Until place_split is called the lower ring covers the whole height (the halves are clamped).
SplitBox add_split_box(System& sys, const SplitBoxSpec& spec, double lid_z);

// Splits the rings at height z (m, above the plate's initial position): the lower ring ends at
// z − gap/2, the upper one starts at z + gap/2. Call with the halves aligned; rebuild the lists.
void place_split(System& sys, const SplitBox& box, double z);

// What the box measures in the current step.
struct BoxReadings {
  double shear_displacement = 0.0;  // m, δℓ: x displacement of the lower half
  double shear_force_upper = 0.0;   // N, T: x force of the grains on the upper ring and the lid
  double shear_force_lower = 0.0;   // N, minus the x force of the grains on the plate and lower ring
  double lid_force = 0.0;           // N, upward force of the grains on the lid
  double height = 0.0;              // m, lid above the plate
  double lid_velocity = 0.0;        // m/s, vertical
};
BoxReadings read_box(const System& sys, const SplitBox& box);

// Volume of the grains over the volume of the box below the lid.
double solid_fraction(const System& sys, const SplitBox& box);

// Area common to two discs of radius R whose centres are δ apart (the shearing section).
double overlap_area(double radius, double offset);

}  // namespace sable
