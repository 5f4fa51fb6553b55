// Head-on impacts run through the whole engine (neighbor search, kernel, integrator), measured
// as an experimenter would: largest overlap and force, contact time, rebound speed.
#pragma once

#include <algorithm>
#include <cmath>

#include "support/test_system.hpp"

namespace sable::test {

struct ImpactResult {
  double max_overlap = 0.0;   // m
  double max_force = 0.0;     // N
  double contact_time = 0.0;  // s
  double speed_out = 0.0;     // m/s, relative separation speed after contact
};

// Two equal grains (or a grain and a plane wall) approaching at relative speed v along x.
inline ImpactResult run_impact(System sys, double v, double skin, bool on_wall) {
  Simulation sim(std::move(sys), skin);
  sim.setup();
  ImpactResult r;
  bool in_contact = false, done = false;
  double t_start = 0.0;
  for (long s = 0; s < 10'000'000 && !done; ++s) {
    sim.step();
    const System& y = sim.system();
    const auto& p = y.particles;
    const std::size_t a = index_of(y, 0);
    double overlap = 0.0, rel = 0.0;
    if (on_wall) {
      const auto c = wall_contact(y.walls[0].shape, y.walls[0].displacement, p.position[a], p.radius[a]);
      overlap = -c.gap;
      rel = p.velocity[a].x;  // separation speed from the wall
    } else {
      const std::size_t b = index_of(y, 1);
      overlap = p.radius[a] + p.radius[b] - norm(p.position[a] - p.position[b]);
      rel = p.velocity[b].x - p.velocity[a].x;
    }
    if (overlap > 0.0) {
      if (!in_contact) t_start = y.time - y.dt;  // contact began within the last step
      in_contact = true;
      r.max_overlap = std::max(r.max_overlap, overlap);
      r.max_force = std::max(r.max_force, std::abs(p.force[a].x));
    } else if (in_contact) {
      r.contact_time = y.time - t_start;
      r.speed_out = rel;
      done = true;
    }
  }
  (void)v;
  return r;
}

}  // namespace sable::test
