#include "sable/sim/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "sable/core/error.hpp"

namespace sable {

double hertz_contact_duration(double m_eff, double r_eff, double e_star, double v) {
  return 2.868 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
}
double hertz_max_overlap(double m_eff, double r_eff, double e_star, double v) {
  return std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
}

TimeStepReport time_step_report(const System& sys, double reference_speed) {
  TimeStepReport r;
  const auto& p = sys.particles;
  const double inf = std::numeric_limits<double>::infinity();
  // Smallest grain of each material, and the smallest overall.
  std::vector<double> rmin(sys.materials.size(), inf), mmin(sys.materials.size(), inf);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto m = static_cast<std::size_t>(p.material[i]);
    rmin[m] = std::min(rmin[m], p.radius[i]);
    mmin[m] = std::min(mmin[m], p.mass(i));
  }
  if (reference_speed <= 0.0) {
    const double g = norm(sys.gravity);
    reference_speed = g > 0.0 ? std::sqrt(2.0 * g * (sys.domain_hi.z - sys.domain_lo.z)) : 1.0;
  }
  r.reference_speed = reference_speed;
  r.rayleigh = inf;
  r.oscillation = inf;
  r.contact_duration = inf;
  const bool hertz = sys.law_names.normal == "hertz";
  for (std::size_t a = 0; a < sys.materials.size(); ++a) {
    if (!std::isfinite(rmin[a])) continue;
    const Material& m = sys.materials[a];
    // Rayleigh step: π R √(ρ/G) / (0.1631 ν + 0.876605) (physics.md, "Time step").
    r.rayleigh = std::min(r.rayleigh, std::numbers::pi * rmin[a] * std::sqrt(m.density / m.shear_modulus()) /
                                          (0.1631 * m.poisson + 0.876605));
    for (std::size_t b = 0; b < sys.materials.size(); ++b) {
      const PairProperties& pp = sys.pair_properties(static_cast<int>(a), static_cast<int>(b));
      const bool grain_b = std::isfinite(rmin[b]);
      // Grain–grain with the smallest grains, or grain–wall (infinite mass and radius).
      const double m_eff = grain_b ? mmin[a] * mmin[b] / (mmin[a] + mmin[b]) : mmin[a];
      const double r_eff = grain_b ? rmin[a] * rmin[b] / (rmin[a] + rmin[b]) : rmin[a];
      double k = pp.normal_stiffness;
      double zeta = std::visit([&](const auto& law) {
        return std::decay_t<decltype(law)>::law::damping_ratio(law.table(static_cast<int>(a), static_cast<int>(b)));
      }, sys.laws.normal);
      double tc = 0.0;
      if (hertz) {
        const double dmax = hertz_max_overlap(m_eff, r_eff, pp.effective_young, reference_speed);
        k = 2.0 * pp.effective_young * std::sqrt(r_eff * dmax);  // tangent stiffness at the deepest overlap
        zeta *= std::sqrt(5.0 / 6.0);  // Tsuji dashpot c = 2√(5/6) β √(k m*) relative to 2√(k m*)
        tc = hertz_contact_duration(m_eff, r_eff, pp.effective_young, reference_speed);
      } else {
        const double w0 = std::sqrt(k / m_eff);
        tc = std::numbers::pi / (w0 * std::sqrt(std::max(1e-300, 1.0 - zeta * zeta)));
      }
      const double w0 = std::sqrt(k / m_eff);
      r.oscillation = std::min(r.oscillation, 2.0 / w0 * (std::sqrt(1.0 + zeta * zeta) - zeta));
      if (grain_b) r.contact_duration = std::min(r.contact_duration, tc);
    }
  }
  r.stable_limit = hertz ? std::min(r.rayleigh, r.oscillation) : r.oscillation;
  if (hertz && sys.dt > 0.3 * r.rayleigh)
    r.notes.push_back("time step above 0.3 of the Rayleigh step: usual practice is 0.1-0.3");
  if (!std::isfinite(r.contact_duration)) r.contact_duration = r.oscillation;
  r.steps_per_contact = r.contact_duration / sys.dt;
  return r;
}

void check_stable_step(const System& sys, double dt, const std::string& file, const std::string& key,
                       const std::string& override_flag) {
  const TimeStepReport r = time_step_report(sys);
  if (dt <= r.stable_limit) return;
  std::ostringstream m;
  m.precision(4);
  m << file << ": key '" << key << "': " << dt << " s is above the stable limit " << r.stable_limit << " s (Rayleigh "
    << r.rayleigh << " s, oscillation limit 2/w0 " << r.oscillation << " s); allowed: (0, " << r.stable_limit << "]";
  if (!override_flag.empty()) m << "; lower it, or pass " << override_flag << " to run anyway";
  throw InputError(m.str());
}

}  // namespace sable
