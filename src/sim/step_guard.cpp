#include "sable/sim/step_guard.hpp"

#include <cmath>
#include <sstream>

namespace sable {
namespace {

constexpr std::int64_t kNone = GrainScan::kNone;

std::string vec(const Vec3& v) {
  std::ostringstream m;
  m.precision(9);
  m << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return m.str();
}

std::string grain(const System& sys, std::size_t i) {
  const auto& p = sys.particles;
  std::ostringstream m;
  m.precision(6);
  m << "particle " << p.id[i] << " (radius " << p.radius[i] << " m) at step " << sys.step << ", time " << sys.time
    << " s: position " << vec(p.position[i]) << " m, velocity " << vec(p.velocity[i]) << " m/s";
  return m.str();
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The owned grain with the given id, or p.owned() if none has it.
std::size_t index_of(const ParticleStore& p, std::int64_t id) {
  std::size_t i = 0;
  while (i < p.owned() && p.id[i] != id) ++i;
  return i;
}

}  // namespace

StepScan step_scan_result(const System& sys, const GuardLimits& limits, const GrainScan& grains) {
  const auto& p = sys.particles;
  const std::int64_t first = grains.first_fault;
  StepScan scan;
  if (first == kNone) return scan;
  const std::size_t i = index_of(p, first);
  std::ostringstream m;
  m.precision(6);
  if (!finite(p.position[i]) || !finite(p.velocity[i])) {
    m << "non-finite position or velocity: " << grain(sys, i);
  } else if (!finite(p.angular_velocity[i])) {
    m << "non-finite angular velocity " << vec(p.angular_velocity[i]) << " rad/s: " << grain(sys, i);
  } else if (!(norm2(p.angular_velocity[i]) < HUGE_VAL)) {
    m << "runaway spin: angular velocity " << vec(p.angular_velocity[i]) << " rad/s, beyond what a double's square holds: "
      << grain(sys, i);
  } else if (!(norm2(p.position[i]) < HUGE_VAL)) {
    m << "runaway position: " << grain(sys, i) << ", beyond what a double's square holds";
  } else {
    const double travel = norm(p.velocity[i]) * sys.dt / p.radius[i];
    m << "runaway speed: " << grain(sys, i) << "; it travels " << travel << " of its radius per step (allowed: "
      << limits.max_travel << ", key guard.max_travel); kinetic energy "
      << 0.5 * norm2(p.velocity[i]) / p.inv_mass[i] << " J";
  }
  m << ". The run diverged: lower the time step (sable check SCENE reports the stable limit) or the impact speed";
  scan.fault = GrainFault{first, m.str()};
  return scan;
}

// Collective: the report of the grain of smallest id over all ranks' findings ("" if none).
std::string report_of_smallest_id(const Comm& comm, const std::optional<GrainFault>& local) {
  const std::int64_t id = local ? local->id : kNone;
  const std::int64_t smallest = -comm.max(-id);
  if (smallest == kNone) return "";
  const int owner = static_cast<int>(comm.max(static_cast<std::int64_t>(id == smallest ? comm.rank() : -1)));
  std::string report = id == smallest ? local->report : std::string();
  comm.broadcast(report, owner);
  return report;
}

std::string deep_overlap_warning(const System& sys) {
  const double deepest = sys.comm.max(sys.deepest_overlap.ratio);
  const auto& p = sys.particles;
  const std::int64_t id = sys.deepest_overlap.ratio == deepest ? sys.deepest_overlap.id : kNone;
  const std::size_t i = index_of(p, id);
  std::optional<GrainFault> local;
  if (i < p.owned()) {
    std::ostringstream m;
    m.precision(3);
    m << "overlap " << 100.0 * deepest << " % of the radius (warned past " << 100.0 * sys.guard.overlap_warning
      << " %, key guard.overlap_warning) for " << grain(sys, i)
      << "; the contact laws are small-overlap theories: the impact is too fast or the contacts too soft for them";
    local = GrainFault{id, m.str()};
  }
  return report_of_smallest_id(sys.comm, local);
}

std::optional<GrainFault> find_containment_fault(const System& sys) {
  const auto& p = sys.particles;
  std::optional<GrainFault> fault;
  for (std::size_t i = 0; i < p.owned(); ++i) {
    if (fault && p.id[i] > fault->id) continue;
    const Vec3& x = p.position[i];
    if (!sys.in_domain(x)) {
      std::ostringstream m;
      m.precision(9);
      m << grain(sys, i) << ": it left the domain [" << sys.domain_lo.x << ", " << sys.domain_hi.x << "] x ["
        << sys.domain_lo.y << ", " << sys.domain_hi.y << "] x [" << sys.domain_lo.z << ", " << sys.domain_hi.z
        << "] m";
      fault = GrainFault{p.id[i], m.str()};
      continue;
    }
    for (const auto& w : sys.walls) {
      // The centre past the surface: the grain is inside the wall's solid or behind a plane.
      const WallContact c = wall_contact(w.shape, w.displacement, x, p.radius[i]);
      if (c.active && c.gap + p.radius[i] < 0.0) {
        std::ostringstream m;
        m.precision(6);
        m << grain(sys, i) << ": its centre is " << -(c.gap + p.radius[i]) << " m past the surface of wall '" << w.name
          << "' (it went through; the contact was too soft for the impact, or the time step too large)";
        fault = GrainFault{p.id[i], m.str()};
        break;
      }
    }
  }
  return fault;
}

void raise_if_any(const Comm& comm, const std::optional<GrainFault>& local) {
  if (!comm.any(local.has_value())) return;
  throw StepFailure(report_of_smallest_id(comm, local));
}

void check_containment(const System& sys) { raise_if_any(sys.comm, find_containment_fault(sys)); }

}  // namespace sable
