#include "sable/shear/direct_shear.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>

#include "sable/io/json_writer.hpp"
#include "sable/io/output_dir.hpp"
#include "sable/io/run_driver.hpp"
#include "sable/io/progress.hpp"
#include "sable/io/series_writer.hpp"
#include "sable/io/snapshot.hpp"
#include "sable/shear/sample_file.hpp"
#include "sable/sim/fabric.hpp"
#include "sable/sim/measure.hpp"
#include "sable/sim/time_step.hpp"
#include "sable/sim/wetting.hpp"

namespace sable {

namespace {

const Vec3 kDown{0, 0, -1};

double normal_load(const DirectShearScene& ds) { return ds.spec.normal_stress * ds.box.section(); }

// The scene's interactions with the grain–grain friction of the sample's material replaced.
PairTable<PairProperties> with_grain_friction(const DirectShearScene& ds, double mu) {
  auto v = ds.scene.base_interactions.values();
  const std::size_t n = ds.scene.base_interactions.materials();
  const auto m = static_cast<std::size_t>(ds.spec.sample.material);
  v[m * n + m].friction = mu;
  return PairTable<PairProperties>(n, std::move(v));
}

double real_friction(const DirectShearScene& ds) {
  const int m = ds.spec.sample.material;
  return ds.scene.base_interactions(m, m).friction;
}

// I = V/(band) √(ρ/σ) of the shear (GDR MiDi 2004), with the sample's density.
double inertial_number(const DirectShearScene& ds) {
  const double rho = ds.scene.system.materials[static_cast<std::size_t>(ds.spec.sample.material)].density;
  return ds.spec.shear.velocity / ds.spec.shear.band_thickness * std::sqrt(rho / ds.spec.normal_stress);
}

// The shear stage's Verlet skin: its own if given, else the scene's (the preparation's).
double shear_skin(const DirectShearScene& ds) { return ds.spec.shear.skin ? *ds.spec.shear.skin : ds.scene.skin; }

void set_lid(System& sys, const DirectShearScene& ds, double damping) {
  Wall& lid = sys.walls[ds.box.lid];
  lid.motion = LoadControl{kDown, normal_load(ds), ds.spec.lid_mass, damping};
}

// What "at rest" means for a stage of the preparation.
enum class Rest {
  poured,  // under gravity alone: past the free-fall time of the loose sample's height, rms grain
           // speed below a fifth of compaction_speed (the lid, not the fall, then sets the motion;
           // frictionless grains never come to rest much further)
  loaded,  // under σ: translational energy below factor × kinetic_ratio × elastic energy, the lid
           // slower than factor × lid_speed, carrying the load within load_tolerance
};

// Unwinds a direct shear run that was asked to stop (a signal) from wherever it is stepping.
struct StopRequested {};

// The preparation's runs: a failed step leaves its diagnostic snapshot in the run's folder; a stop
// unwinds (no checkpoint: a rerun reads the prepared sample once it is cached, or prepares it
// again to the same bits).
RunDriver preparation_driver(Simulation& sim, const DirectShearScene& ds, const DirectShearOptions& opt) {
  RunDriver driver(sim, opt.write_outputs ? opt.out_dir : "", ds.scene.text);
  driver.set_checkpoints(false);
  return driver;
}

RunEnd run_or_unwind(RunDriver& driver, std::int64_t count) {
  const RunEnd end = driver.run(count);
  if (end == RunEnd::stopped) throw StopRequested{};
  return end;
}

// Steps until the packing is at rest (Equilibrium); throws RunError past max_duration.
std::int64_t settle(Simulation& sim, const DirectShearScene& ds, const DirectShearOptions& opt, const std::string& label,
                    Rest rest, double factor) {
  const Equilibrium& q = ds.spec.equilibrium;
  System& sys = sim.system();
  sim.start_stage();
  const double load = normal_load(ds);
  ExactSum masses[1];
  for (std::size_t i = 0; i < sys.particles.owned(); ++i) masses[0].add(sys.particles.mass(i));
  sys.comm.sum(std::span<ExactSum>(masses));  // over all ranks, exactly: the rest test depends on it
  const double mass = masses[0].value();
  const auto max_steps = static_cast<std::int64_t>(std::ceil(q.max_duration / sys.dt));
  const double g = norm(sys.gravity);
  const double fall_time = g > 0.0 ? std::sqrt(2.0 * read_box(sys, ds.box).height / g) : 0.0;
  Progress progress(opt.progress_bar && sys.comm.root());
  const std::int64_t first = sys.step;
  std::string fig;
  RunDriver driver = preparation_driver(sim, ds, opt);
  driver.add({q.check_every, first, [&] {
                sim.sync_ghosts();
                const Measurement m = measure(sys, sim.neighbors());
                const BoxReadings b = read_box(sys, ds.box);
                // Translational energy only: without friction nothing stops a grain's spin, and spin
                // does not move the packing.
                const double ke = m.energy.kinetic_translational;
                const double rms_speed = std::sqrt(2.0 * ke / mass);
                char text[200];
                bool at_rest = false;
                if (rest == Rest::poured) {
                  std::snprintf(text, sizeof text, "rms speed %.3g m/s", rms_speed);
                  at_rest = sim.stage_time() > fall_time && rms_speed < 0.2 * ds.spec.preparation.compaction_speed;
                } else {
                  std::snprintf(text, sizeof text, "c=%.4f KE/Ee=%.2g lid %.3g m/s load %.3f", solid_fraction(sys, ds.box),
                                m.energy.elastic > 0 ? ke / m.energy.elastic : 0.0, b.lid_velocity, b.lid_force / load);
                  at_rest = ke < factor * q.kinetic_ratio * m.energy.elastic &&
                            std::abs(b.lid_velocity) < factor * q.lid_speed &&
                            std::abs(b.lid_force / load - 1.0) < q.load_tolerance;
                }
                fig = text;
                if (sys.comm.root())
                  progress.update(std::min(1.0, static_cast<double>(sys.step - first) / static_cast<double>(max_steps)),
                                  label, fig);
                return at_rest;
              }});
  // Checked every check_every steps up to the first check at or past max_steps.
  const std::int64_t checks = (max_steps + q.check_every - 1) / q.check_every;
  const RunEnd end = run_or_unwind(driver, std::max<std::int64_t>(1, checks) * q.check_every);
  progress.finish();
  if (end != RunEnd::ended)
    throw RunError(label + ": not at rest after " + std::to_string(q.max_duration) + " s (" + fig +
                   "); raise direct_shear.equilibrium.max_duration or relax its criteria");
  return driver.steps();
}

// Brings the lid down to a gap above the highest grain, so that loading starts at contact.
void lower_lid_onto(System& sys, const SplitBox& box, double gap) {
  const auto& p = sys.particles;
  double top = 0.0;
  for (std::size_t i = 0; i < p.owned(); ++i) top = std::max(top, p.position[i].z + p.radius[i]);
  top = sys.comm.max(top);
  Wall& lid = sys.walls[box.lid];
  lid.displacement.z = top + gap - std::get<Plane>(lid.shape).point.z;
  lid.velocity = {};
}

// Returns the grain–grain friction from mu_from to the real value in `stages` equal steps spread
// over `duration`, so that contacts slip a few at a time instead of all at once.
std::int64_t restore_friction(Simulation& sim, const DirectShearScene& ds, const DirectShearOptions& opt, double mu_from,
                              double mu_to, double duration, const std::string& label) {
  constexpr int stages = 20;
  System& sys = sim.system();
  const auto per_stage = static_cast<std::int64_t>(std::ceil(duration / stages / sys.dt));
  Progress progress(opt.progress_bar && sys.comm.root());
  RunDriver driver = preparation_driver(sim, ds, opt);
  for (int k = 1; k <= stages; ++k) {
    const double mu = mu_from + (mu_to - mu_from) * k / stages;
    sys.pair_properties = k == stages ? ds.scene.base_interactions : with_grain_friction(ds, mu);
    sys.rebind_laws();
    run_or_unwind(driver, per_stage);
    char fig[96];
    std::snprintf(fig, sizeof fig, "friction %.4f c=%.4f", mu, solid_fraction(sys, ds.box));
    if (sys.comm.root()) progress.update(static_cast<double>(k) / stages, label, fig);
  }
  progress.finish();
  return per_stage * stages;
}

struct TrialResult {
  PreparationTrial trial;
  SampleState state;
};

// One preparation with grain friction mu (docs/user-guide.md, "Preparation"): the loose gas poured
// under gravity, the lid lowered onto it and σ applied through a damper that caps the lid's speed
// at compaction_speed, the real friction restored in stages under σ, then the sample brought to rest
// under the same damper.
TrialResult run_trial(const DirectShearScene& ds, double mu, int k, const DirectShearOptions& opt) {
  const PreparationSpec& p = ds.spec.preparation;
  System sys = ds.scene.system;
  sys.law_names.cohesion = "none";  // prepared dry; the water goes in before the shear
  sys.pair_properties = with_grain_friction(ds, mu);
  sys.rebind_laws();
  const double load = normal_load(ds);
  Simulation sim(std::move(sys), ds.scene.skin, Distribution::replicated, ds.scene.parallel);
  sim.watch_stop(opt.stop);
  sim.setup();
  const double factor = ds.spec.equilibrium.compaction_factor;
  char label[96];
  TrialResult r;
  r.trial.friction = mu;
  std::snprintf(label, sizeof label, "trial %d (friction %.4f): pour", k, mu);
  r.trial.steps = settle(sim, ds, opt, label, Rest::poured, factor);

  lower_lid_onto(sim.system(), ds.box, p.lid_gap);
  set_lid(sim.system(), ds, load / p.compaction_speed);
  sim.setup();
  std::snprintf(label, sizeof label, "trial %d (friction %.4f): load", k, mu);
  r.trial.steps += settle(sim, ds, opt, label, Rest::loaded, factor);

  std::snprintf(label, sizeof label, "trial %d (friction %.4f): restore friction", k, mu);
  r.trial.steps += restore_friction(sim, ds, opt, mu, real_friction(ds), p.friction_ramp, label);

  // Still through the damper: at rest it carries under lid_speed × N / compaction_speed, within the
  // load tolerance, and taking it away while the lid still moves would drop the lid onto the grains.
  std::snprintf(label, sizeof label, "trial %d (friction %.4f): consolidate", k, mu);
  r.trial.steps += settle(sim, ds, opt, label, Rest::loaded, 1.0);
  r.trial.solid_fraction = solid_fraction(sim.system(), ds.box);
  r.state = capture_sample(sim.system());
  if (sim.system().comm.root())
    std::fprintf(stderr, "[sable] trial %d: preparation friction %.4f -> solid fraction %.4f (%lld steps)\n", k, mu,
               r.trial.solid_fraction, static_cast<long long>(r.trial.steps));
  return r;
}

SampleState search_preparation(const DirectShearScene& ds, const DirectShearOptions& opt) {
  const PreparationSpec& p = ds.spec.preparation;
  std::vector<TrialResult> results;
  auto evaluate = [&](double mu) {
    results.push_back(run_trial(ds, mu, static_cast<int>(results.size()) + 1, opt));
    return results.back().trial.solid_fraction;
  };
  std::size_t chosen = 0;
  if (!p.target_solid_fraction) {
    evaluate(p.friction.value_or(real_friction(ds)));
  } else {
    chosen = search_preparation_friction(*p.target_solid_fraction, p.tolerance, p.max_trials,
                                         p.friction.value_or(real_friction(ds)), p.max_friction, evaluate,
                                         ds.scene.file + ": key 'direct_shear.preparation.target_solid_fraction'");
  }
  SampleState state = std::move(results[chosen].state);
  state.key = ds.preparation_key;
  state.preparation_friction = results[chosen].trial.friction;
  state.solid_fraction = results[chosen].trial.solid_fraction;
  for (const auto& r : results) {
    state.trial_friction.push_back(r.trial.friction);
    state.trial_solid_fraction.push_back(r.trial.solid_fraction);
  }
  return state;
}

std::string sample_path(const DirectShearScene& ds) {
  return ds.spec.preparation.cache_dir + "/sample-" + ds.preparation_key + ".h5";  // shared by scenes of one preparation
}

std::vector<Column> shear_columns() {
  return {{"step", "-"}, {"time", "s"}, {"shear_displacement", "m"}, {"shear_force_upper", "N"},
          {"shear_force_lower", "N"}, {"shear_stress", "Pa"}, {"normal_stress", "Pa"}, {"lid_stress", "Pa"},
          {"height_change", "m"}, {"height", "m"}, {"solid_fraction", "-"}, {"coordination", "-"},
          {"contacts", "-"}, {"wall_contacts", "-"}, {"bridges", "-"}, {"fabric_xx", "-"}, {"fabric_yy", "-"},
          {"fabric_zz", "-"}, {"fabric_xz", "-"}, {"fabric_alpha", "deg"}, {"fabric_anisotropy", "-"}, {"fabric_f1", "-"}, {"fabric_f2", "-"},
          {"fabric_f3", "-"}, {"mean_normal_force", "N"},
          {"strong_mean_normal_force", "N"}, {"strong_fraction", "-"}, {"max_normal_force", "N"},
          {"max_cohesion_force", "N"}, {"water_in_bridges", "m3"}, {"water_on_grains", "m3"},
          {"water_total", "m3"}, {"inertial_number", "-"}, {"kinetic_energy", "J"}, {"elastic_energy", "J"},
          {"dissipated_damping", "J"}, {"dissipated_friction", "J"}, {"work_walls", "J"}, {"energy_balance", "J"}};
}

struct ShearRow {
  std::vector<double> values;
  double displacement, tau, height_change;
  double packing_step;  // the packing's stable step at this row (s)
};

ShearRow shear_row(const DirectShearScene& ds, Simulation& sim, double h0, double inertial) {
  sim.sync_ghosts();
  const System& sys = sim.system();
  const BoxReadings b = read_box(sys, ds.box);
  const double S = ds.box.section();
  const double area = ds.spec.shear.corrected_area ? overlap_area(ds.box.radius, b.shear_displacement) : S;
  const Measurement m = measure(sys, sim.neighbors());
  const NetworkStats net = network_stats(sys, sim.neighbors());
  const WaterBudget water = water_budget(sys, sim.neighbors());
  const auto& e = m.energy;
  const double tau = b.shear_force_upper / area;
  const double alpha = major_direction_inclination(net.fabric, {1, 0, 0}, {0, 0, 1});
  const double anisotropy = in_plane_anisotropy(net.fabric, {1, 0, 0}, {0, 0, 1});
  const PrincipalAxes principal = principal_axes(net.fabric);
  const double grains = static_cast<double>(sys.comm.sum(static_cast<std::int64_t>(sys.particles.owned())));
  ShearRow r;
  r.displacement = b.shear_displacement;
  r.tau = tau;
  r.height_change = b.height - h0;
  r.packing_step = m.contacts.packing_step;
  r.values = {static_cast<double>(sys.step), sys.time, b.shear_displacement, b.shear_force_upper, b.shear_force_lower, tau,
              normal_load(ds) / area, b.lid_force / area, b.height - h0, b.height, solid_fraction(sys, ds.box),
              2.0 * static_cast<double>(net.contacts) / grains, static_cast<double>(net.contacts),
              static_cast<double>(m.contacts.wall_contacts), static_cast<double>(net.bridges), net.fabric[0][0],
              net.fabric[1][1], net.fabric[2][2], net.fabric[0][2], alpha, anisotropy, principal.values[0],
              principal.values[1], principal.values[2], net.mean_normal_force,
              net.strong_mean_normal_force,
              net.contacts > 0 ? static_cast<double>(net.strong_contacts) / static_cast<double>(net.contacts) : 0.0,
              net.max_normal_force, net.max_cohesion_force, water.in_bridges, water.on_grains, water.total(), inertial, e.kinetic(), e.elastic, e.dissipated_damping,
              e.dissipated_friction, e.work_walls, e.balance()};
  return r;
}

}  // namespace

std::size_t search_preparation_friction(double target, double tolerance, int max_trials, double start_friction,
                                        double max_friction, const std::function<double(double)>& solid_fraction_of,
                                        const std::string& where) {
  std::vector<PreparationTrial> trials;
  auto run = [&](double mu) {
    trials.push_back({mu, solid_fraction_of(mu), 0});
    return trials.back().solid_fraction - target;
  };
  auto range = [&](const char* end, double mu, double reached) {
    double lo = reached, hi = reached;
    for (const auto& t : trials) {
      lo = std::min(lo, t.solid_fraction);
      hi = std::max(hi, t.solid_fraction);
    }
    char b[160];
    std::snprintf(b, sizeof b, " packing this preparation gives (%.4f with friction %.4f); allowed: %.4f to %.4f",
                  reached, mu, lo, hi);
    return where + ": " + std::to_string(target) + " is " + end + b;
  };
  // f(μ) = c(μ) − target falls with μ: no friction gives the densest packing, max_friction the loosest.
  const double f0 = run(start_friction);
  if (std::abs(f0) <= tolerance) return 0;
  double mu_dense = 0.0, mu_loose = max_friction, f_dense = 0.0, f_loose = 0.0;
  if (f0 > 0.0) {  // too dense: the loose end brackets
    mu_dense = start_friction;
    f_dense = f0;
    f_loose = run(mu_loose);
    if (std::abs(f_loose) <= tolerance) return 1;
    if (f_loose > 0.0) throw InputError(range("below the loosest", mu_loose, trials.back().solid_fraction));
  } else {
    mu_loose = start_friction;
    f_loose = f0;
    f_dense = run(mu_dense);
    if (std::abs(f_dense) <= tolerance) return 1;
    if (f_dense < 0.0) throw InputError(range("above the densest", mu_dense, trials.back().solid_fraction));
  }
  // Regula falsi with the Illinois correction: the bracket shrinks from both sides.
  int side = 0;
  while (static_cast<int>(trials.size()) < max_trials) {
    const double mu = (mu_dense * f_loose - mu_loose * f_dense) / (f_loose - f_dense);
    const double f = run(mu);
    if (std::abs(f) <= tolerance) return trials.size() - 1;
    if (f > 0.0) {
      mu_dense = mu;
      f_dense = f;
      if (side == 1) f_loose *= 0.5;
      side = 1;
    } else {
      mu_loose = mu;
      f_loose = f;
      if (side == -1) f_dense *= 0.5;
      side = -1;
    }
  }
  std::string tried;
  for (const auto& t : trials) {
    char b[64];
    std::snprintf(b, sizeof b, " (%.4f -> %.4f)", t.friction, t.solid_fraction);
    tried += b;
  }
  throw RunError("no preparation friction gave solid fraction " + std::to_string(target) + " ± " +
                 std::to_string(tolerance) + " in " + std::to_string(trials.size()) +
                 " trials (friction -> solid fraction):" + tried +
                 "; raise direct_shear.preparation.max_trials or tolerance");
}

PreparedSample prepare_sample(const DirectShearScene& ds, const DirectShearOptions& opt) {
  PreparedSample out;
  out.file = sample_path(ds);
  SampleState state;
  if (opt.use_cache && std::filesystem::exists(out.file)) {
    state = read_sample(out.file, ds.preparation_key);
    out.from_cache = true;
    if (ds.scene.system.comm.root())
      std::fprintf(stderr, "[sable] prepared sample read from %s (solid fraction %.4f, preparation friction %.4f)\n",
                 out.file.c_str(), state.solid_fraction, state.preparation_friction);
  } else {
    if (ds.scene.system.comm.root())
      std::fprintf(stderr, "[sable] preparing the sample: %lld grains%s\n", static_cast<long long>(ds.spec.sample.count),
                 ds.spec.preparation.target_solid_fraction
                     ? (", target solid fraction " + std::to_string(*ds.spec.preparation.target_solid_fraction)).c_str()
                     : "");
    state = search_preparation(ds, opt);
    if (opt.use_cache) {
      // Every rank holds the whole sample; rank 0 writes it, the others wait until it is there.
      const Comm& comm = ds.scene.system.comm;
      if (comm.root()) {
        std::filesystem::create_directories(ds.spec.preparation.cache_dir);
        write_sample(out.file, state);
        std::fprintf(stderr, "[sable] prepared sample saved to %s\n", out.file.c_str());
      }
      comm.barrier();
    }
  }
  for (std::size_t k = 0; k < state.trial_friction.size(); ++k)
    out.trials.push_back({state.trial_friction[k], state.trial_solid_fraction[k], 0});
  out.system = ds.scene.system;
  restore_sample(state, out.system, out.file);
  return out;
}

void check_direct_shear_steps(const DirectShearScene& ds) {
  check_stable_step(ds.scene.system, ds.scene.system.dt, ds.scene.file, "time_step", "--allow-unstable-dt");
  if (ds.spec.shear.time_step)
    check_stable_step(ds.scene.system, *ds.spec.shear.time_step, ds.scene.file, "direct_shear.shear.time_step");
}

namespace {

// What the shear carries from its start to its end, through any restart (RunPosition::carried).
struct ShearState {
  double start_height = 0.0;         // m, of the prepared sample, before the split
  double solid_fraction = 0.0;       // at the start of the shear
  double creep_height_change = 0.0;  // m
  double preparation_friction = 0.0;
  double packing_step = 0.0;         // s, at the first row
  double peak = 0.0;                 // Pa, of the rows so far
  double residual_sum = 0.0;         // Pa, τ of the rows past 80 % of the displacement, summed in order
  double residual_rows = 0.0;
  double height_change = 0.0;        // m, of the last row

  // Every member under its name in a snapshot: what carried() writes, from() reads.
  static constexpr std::pair<const char*, double ShearState::*> kCarried[] = {
      {"start_height", &ShearState::start_height},
      {"solid_fraction", &ShearState::solid_fraction},
      {"creep_height_change", &ShearState::creep_height_change},
      {"preparation_friction", &ShearState::preparation_friction},
      {"packing_step", &ShearState::packing_step},
      {"peak_shear_stress", &ShearState::peak},
      {"residual_sum", &ShearState::residual_sum},
      {"residual_rows", &ShearState::residual_rows},
      {"height_change", &ShearState::height_change}};

  std::vector<std::pair<std::string, double>> carried() const {
    std::vector<std::pair<std::string, double>> out;
    for (const auto& [name, member] : kCarried) out.emplace_back(name, this->*member);
    return out;
  }
  static ShearState from(const RunPosition& at, const std::string& file) {
    ShearState st;
    for (const auto& [name, member] : kCarried) st.*member = at.value(name, file);
    return st;
  }
};

// The shear's settings on a prepared (or restored) system: the box split at mid-height of the
// sample, the lower half translated, the lid carrying σ, the shear's own time step.
void set_up_shear(System& sys, const DirectShearScene& ds, double start_height) {
  place_split(sys, ds.box, 0.5 * start_height);
  const Vec3 v{ds.spec.shear.velocity, 0, 0};
  sys.walls[ds.box.bottom].motion = VelocityProfile::constant(v);
  sys.walls[ds.box.lower_ring].motion = VelocityProfile::constant(v);
  sys.walls[ds.box.upper_ring].motion = VelocityProfile::constant({});
  if (ds.spec.shear.constant_volume) {
    sys.walls[ds.box.lid].motion = VelocityProfile::constant({});
    sys.walls[ds.box.lid].velocity = {};
  } else {
    set_lid(sys, ds, ds.spec.lid_damping);
  }
  if (ds.spec.shear.time_step) sys.dt = *ds.spec.shear.time_step;
}

std::int64_t shear_steps(const DirectShearScene& ds, double dt) {
  return static_cast<std::int64_t>(std::ceil(ds.spec.shear.displacement / (ds.spec.shear.velocity * dt)));
}

// Shears from step `done` of the shear (0: its start) to its end through the run driver: series
// rows, snapshots (each one a checkpoint), progress; then the final snapshot and summary.json.
DirectShearSummary shear(const DirectShearScene& ds, Simulation& sim, ShearState st, std::int64_t done,
                         DirectShearSummary summary, const DirectShearOptions& opt,
                         std::chrono::steady_clock::time_point t0) {
  const System& s = sim.system();
  const bool root = s.comm.root();
  const double inertial = inertial_number(ds);
  const std::int64_t n_steps = shear_steps(ds, s.dt);
  const std::int64_t origin = s.step - done;  // the shear's first step
  const std::int64_t every = ds.scene.output.series_every;
  std::unique_ptr<SeriesWriter> series;
  if (opt.write_outputs && root) series = std::make_unique<SeriesWriter>(summary.out_dir + "/series.csv", shear_columns());
  RunDriver driver(sim, summary.out_dir, ds.scene.text);
  driver.set_position([&] { return RunPosition{0, s.step - origin, sim.stage_start(), st.carried()}; });
  Progress progress(opt.progress_bar && root);
  auto record = [&] {
    const ShearRow r = shear_row(ds, sim, st.start_height, inertial);
    if (!std::isfinite(r.tau)) throw RunError("non-finite shear force at step " + std::to_string(s.step));
    if (series) series->row(r.values);
    st.peak = std::max(st.peak, r.tau);
    if (r.displacement >= 0.8 * ds.spec.shear.displacement) {
      st.residual_sum += r.tau;
      st.residual_rows += 1.0;
    }
    st.height_change = r.height_change;
    char fig[160];
    std::snprintf(fig, sizeof fig, "dl=%.3f mm tau=%.1f kPa dh=%+.3f mm", 1e3 * r.displacement, 1e-3 * r.tau,
                  1e3 * r.height_change);
    if (root) progress.update(static_cast<double>(s.step - origin) / static_cast<double>(n_steps), "shear", fig);
    return r;
  };
  if (done == 0) {
    st.packing_step = record().packing_step;
    // `sable check` accepts the pair's stable limit, not the loaded packing's: at 0.6 of the pair
    // limit the study's linear packing shears at half its strength and dilates the wrong way
    // (docs/performance.md, speed against error). Warn, and keep the figure in summary.json.
    if (root && s.dt > st.packing_step)
      std::fprintf(stderr,
                   "[sable] warning: the shear's time step %.3g s is above the loaded packing's stable step %.3g s "
                   "(2/sqrt(2 Z_max k/m), docs/physics.md): its results are not to be trusted; lower "
                   "direct_shear.shear.time_step\n",
                   s.dt, st.packing_step);
  }
  driver.add({every, origin, [&] {
                record();
                return false;
              }});
  if (opt.write_outputs && ds.scene.output.snapshot_every > 0)
    driver.add({ds.scene.output.snapshot_every, origin, [&] {
                  driver.snapshot();
                  return false;
                }});
  const auto loop_start = std::chrono::steady_clock::now();
  const PhaseTimer phases_before = sim.timer();
  const RunEnd end = driver.run(std::max<std::int64_t>(0, n_steps - done));
  if (end == RunEnd::stopped) {
    if (root) progress.finish();
    summary.stopped = true;
    summary.last_snapshot = driver.checkpoint();
    return summary;
  }
  if (n_steps % every != 0) record();  // the last row
  if (root) progress.finish();
  summary.shear_loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  summary.shear_phases = sim.timer().since(phases_before);
  summary.shear_phase_spread = phase_spread(s.comm, summary.shear_phases);
  driver.snapshot();

  summary.solid_fraction = st.solid_fraction;
  summary.creep_height_change = st.creep_height_change;
  summary.preparation_friction = st.preparation_friction;
  summary.packing_step = st.packing_step;
  summary.peak_shear_stress = st.peak;
  summary.residual_shear_stress = st.residual_rows > 0.0 ? st.residual_sum / st.residual_rows : 0.0;
  summary.final_height_change = st.height_change;
  summary.steps = n_steps;
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (opt.write_outputs && root) {
    // Written last: its presence marks a finished run (scripts/study.py resumes from it). A packing
    // without contacts has an infinite packing step: null.
    JsonObject json;
    json.add("scene", ds.scene.name)
        .add("laws", s.law_names.normal + "/" + s.law_names.tangential + "/" + s.law_names.cohesion)
        .add("normal_stress", ds.spec.normal_stress)
        .add("solid_fraction", summary.solid_fraction)
        .add("preparation_friction", summary.preparation_friction)
        .add("peak_shear_stress", summary.peak_shear_stress)
        .add("residual_shear_stress", summary.residual_shear_stress)
        .add("final_height_change", summary.final_height_change)
        .add("creep_height_change", summary.creep_height_change)
        .add("shear_velocity", ds.spec.shear.velocity)
        .add("inertial_number", inertial_number(ds))
        .add("constant_volume", ds.spec.shear.constant_volume)
        .add("time_step", s.dt)
        .add("packing_step", summary.packing_step)
        .add("skin", shear_skin(ds))
        .add("seed", static_cast<std::uint64_t>(ds.spec.sample.seed))
        .add("steps", static_cast<std::int64_t>(summary.steps))
        .add("wall_seconds", summary.wall_seconds);
    write_file_atomically(summary.out_dir + "/summary.json", json.text());
  }
  return summary;
}

}  // namespace

DirectShearSummary run_direct_shear(const DirectShearScene& ds, const DirectShearOptions& opt) {
  check_direct_shear_steps(ds);  // before the preparation: a refused scene writes nothing
  DirectShearSummary summary;
  const auto t0 = std::chrono::steady_clock::now();
  // Rank 0 writes the files; snapshots are written by all ranks together.
  const Comm comm = ds.scene.system.comm;
  const bool root = comm.root();
  if (opt.write_outputs) summary.out_dir = open_run_folder(comm, opt.out_dir, ds.scene.name, ds.scene.text);
  DirectShearOptions here = opt;
  here.out_dir = summary.out_dir;  // the folder chosen, for diagnostic snapshots
  PreparedSample prepared;
  try {
    prepared = prepare_sample(ds, here);
  } catch (const StopRequested&) {
    summary.stopped = true;
    return summary;
  }
  if (opt.write_outputs && root) {
    std::string csv = "trial [-],preparation_friction [-],solid_fraction [-]\n";
    for (std::size_t k = 0; k < prepared.trials.size(); ++k) {
      char b[96];
      std::snprintf(b, sizeof b, "%zu,%.17g,%.17g\n", k + 1, prepared.trials[k].friction, prepared.trials[k].solid_fraction);
      csv += b;
    }
    write_file_atomically(summary.out_dir + "/preparation.csv", csv);
  }
  ShearState st;
  st.preparation_friction = prepared.trials.empty() ? 0.0 : prepared.trials.back().friction;
  System sys = std::move(prepared.system);
  st.start_height = read_box(sys, ds.box).height;
  set_up_shear(sys, ds, st.start_height);
  st.creep_height_change = sys.walls[ds.box.lid].velocity.z * ds.spec.shear.displacement / ds.spec.shear.velocity;
  Simulation sim(std::move(sys), shear_skin(ds), Distribution::replicated, ds.scene.parallel);
  sim.watch_stop(opt.stop);
  // Measured on the simulation's system: before it, every rank holds every grain.
  st.solid_fraction = solid_fraction(sim.system(), ds.box);
  if (root)
    std::fprintf(stderr,
                 "[sable] shear at %.4g m/s (inertial number %.3g) from solid fraction %.4f; the lid still creeps at "
                 "%.3g m/s (%.3g mm over the shear)\n",
                 ds.spec.shear.velocity, inertial_number(ds), st.solid_fraction, sim.system().walls[ds.box.lid].velocity.z,
                 1e3 * st.creep_height_change);
  sim.setup();
  if (ds.spec.wetting.water) {
    const auto n = wet_contacts(sim.system(), sim.neighbors(), *ds.spec.wetting.water,
                                ds.scene.file + ": key 'direct_shear.wetting.water'");
    sim.setup();  // forces with the bridges
    if (root)
      std::fprintf(stderr, "[sable] wet sample: %.4g m3 of water in %lld bridges (%.4g m3 each)\n",
                   *ds.spec.wetting.water, static_cast<long long>(n), *ds.spec.wetting.water / static_cast<double>(n));
  }
  sim.start_stage();
  return shear(ds, sim, st, 0, std::move(summary), opt, t0);
}

bool is_direct_shear_checkpoint(const Checkpoint& cp) { return scene_text_has_key(cp.scene_text, "direct_shear"); }

DirectShearSummary resume_direct_shear(Checkpoint&& cp, const std::string& scene_file, const DirectShearOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string where = "--restart " + cp.path;
  refuse_diagnostic(cp);
  const DirectShearScene ds = load_direct_shear_text(cp.scene_text, cp.path + ":scene");
  if (!scene_file.empty() && read_scene_file(scene_file) != cp.scene_text)
    throw InputError(where + ": the snapshot was run with another scene than " + scene_file +
                     " (compare its 'scene' dataset); give no scene to continue with the snapshot's own");
  const ShearState st = ShearState::from(cp.at, where);
  const std::int64_t done = cp.at.stage_step;
  System sys = ds.scene.system;
  set_up_shear(sys, ds, st.start_height);
  restore_checkpoint(cp, sys);
  const std::int64_t n_steps = shear_steps(ds, sys.dt);
  if (cp.at.stage != 0 || done > n_steps)
    throw InputError(where + ": not a snapshot of the shear (step " + std::to_string(done) + " of " +
                     std::to_string(n_steps) + ")");
  DirectShearSummary summary;
  const Comm comm = sys.comm;
  if (opt.write_outputs) summary.out_dir = open_run_folder(comm, opt.out_dir, ds.scene.name, ds.scene.text);
  Simulation sim(std::move(sys), shear_skin(ds), Distribution::partitioned, ds.scene.parallel);
  sim.set_stage_start(cp.at.stage_start);
  sim.resume(std::move(cp.history));
  sim.watch_stop(opt.stop);
  if (comm.root())
    std::fprintf(stderr, "[sable] continuing the shear of %s from step %lld (%lld of %lld shear steps done)\n",
                 cp.path.c_str(), static_cast<long long>(cp.step), static_cast<long long>(done),
                 static_cast<long long>(n_steps));
  return shear(ds, sim, st, done, std::move(summary), opt, t0);
}

}  // namespace sable
