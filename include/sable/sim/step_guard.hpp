// Guards against a run going on in a state it cannot recover from. Two checks:
//   the step check, after every drift (in the drift's own pass over the grains, GrainScan):
//     every value finite, and no grain travelling more than `max_travel` of its radius in one step
//     (contacts are then no longer resolved and the kinetic energy runs away);
//   check_containment, at every neighbor rebuild (when the wall list is built anyway):
//     every grain inside the domain and no grain centre past a wall's surface (it went through).
// A failure is a StepFailure thrown on every rank with the same report: the grain of smallest id
// that failed, with its position, velocity and the quantity that failed.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "sable/core/error.hpp"
#include "sable/sim/guard_limits.hpp"
#include "sable/sim/system.hpp"

namespace sable {

// The per-grain part of the step check, for any pass over the owned grains (the integrator's drift
// pass runs it on each grain it has just moved): the smallest id of a grain that fails. Written so
// that a NaN fails: every comparison with a NaN is false.
struct GrainScan {
  static constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::int64_t first_fault = kNone;

  // travel2 = (max_travel / dt)²: the largest allowed |v|² per radius².
  static double travel2(const GuardLimits& limits, double dt) { return limits.max_travel * limits.max_travel / (dt * dt); }
  void look(const ParticleStore& p, std::size_t i, double travel2) {
    const double r2 = p.radius[i] * p.radius[i];
    const bool ok = norm2(p.velocity[i]) <= travel2 * r2 && norm2(p.angular_velocity[i]) < HUGE_VAL &&
                    norm2(p.position[i]) < HUGE_VAL;
    if (!ok && p.id[i] < first_fault) first_fault = p.id[i];
  }
};

// What failed on this rank (empty if nothing did); local, no communication.
struct GrainFault {
  std::int64_t id = 0;
  std::string report;
};
struct StepScan {
  std::optional<GrainFault> fault;
};
// The report of a scan of every owned grain (local).
StepScan step_scan_result(const System& sys, const GuardLimits& limits, const GrainScan& scan);
std::optional<GrainFault> find_containment_fault(const System& sys);

// Collective: the warning for the deepest overlap over all ranks (the grain of smallest id among
// those at the largest value), for a run that just went past guard.overlap_warning.
std::string deep_overlap_warning(const System& sys);

// Collective: throws StepFailure on every rank if any rank has a fault (the smallest id's report).
void raise_if_any(const Comm& comm, const std::optional<GrainFault>& local);

// The containment check with its reduction (the rebuild's).
void check_containment(const System& sys);

}  // namespace sable
