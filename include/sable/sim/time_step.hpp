// Time-step criteria: the Rayleigh step of each grain material, the oscillation limit of the
// stiffest contact, the contact duration and the steps it takes.
#pragma once

#include <string>
#include <vector>

#include "sable/sim/system.hpp"

namespace sable {

struct TimeStepReport {
  double rayleigh = 0.0;          // s, smallest over grain materials (Hertz criterion)
  double oscillation = 0.0;       // s, 2/ω0 (√(1+ζ²) − ζ) for the stiffest contact: the central-difference limit
  double stable_limit = 0.0;      // s, the step the run refuses to exceed
  double contact_duration = 0.0;  // s, shortest over grain–grain pairs
  double reference_speed = 0.0;   // m/s, impact speed used for the Hertz duration
  double steps_per_contact = 0.0;  // contact_duration / dt
  std::vector<std::string> notes;
};

// reference_speed (m/s) sets the impact speed for Hertz estimates; ≤ 0 picks √(2 g H) with H the
// domain height (or 1 m/s without gravity).
TimeStepReport time_step_report(const System& sys, double reference_speed = 0.0);

// Refuses (InputError naming `file`, `key`, the limit and the allowed range) a step dt above the
// stable limit of the system's laws. `override_flag`, if given, is the command-line flag that would
// run it anyway, and the message offers it.
void check_stable_step(const System& sys, double dt, const std::string& file, const std::string& key,
                       const std::string& override_flag = "");

// Hertz impact of two bodies at approach speed v (Johnson 1985, physics.md).
double hertz_contact_duration(double m_eff, double r_eff, double e_star, double v);
double hertz_max_overlap(double m_eff, double r_eff, double e_star, double v);

}  // namespace sable
