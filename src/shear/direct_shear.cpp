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

// Runs `count` steps at once (Simulation::advance); unwinds if a stop was asked for.
std::int64_t run_steps(Simulation& sim, std::int64_t count) {
  const std::int64_t done = sim.advance(count);
  if (sim.stop_requested()) throw StopRequested{};
  return done;
}

// A step failed (StepFailure, on every rank): a diagnostic snapshot of the state, and the report
// with its path.
[[noreturn]] void fail_with_diagnostic(const StepFailure& e, Simulation& sim, const DirectShearScene& ds,
                                       const DirectShearOptions& opt) {
  if (!opt.write_outputs) throw e;
  const std::string path = diagnostic_path(opt.out_dir, sim.system().step);
  sim.sync_ghosts();
  write_snapshot(path, sim.system(), sim.neighbors(), ds.scene.text, {}, e.what());
  throw StepFailure(std::string(e.what()) + "\ndiagnostic snapshot of the failed step: " + path);
}

// Steps until the packing is at rest (Equilibrium); throws RunError past max_duration.
std::int64_t settle(Simulation& sim, const DirectShearScene& ds, const std::string& label, bool progress_bar,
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
  Progress progress(progress_bar && sys.comm.root());
  std::int64_t s = 0;
  while (true) {
    s += run_steps(sim, q.check_every - s % q.check_every);
    sim.sync_ghosts();
    const Measurement m = measure(sys, sim.neighbors());
    const BoxReadings b = read_box(sys, ds.box);
    // Translational energy only: without friction nothing stops a grain's spin, and spin does not
    // move the packing.
    const double ke = m.energy.kinetic_translational;
    const double rms_speed = std::sqrt(2.0 * ke / mass);
    char fig[200];
    bool at_rest = false;
    if (rest == Rest::poured) {
      std::snprintf(fig, sizeof fig, "rms speed %.3g m/s", rms_speed);
      at_rest = sim.stage_time() > fall_time && rms_speed < 0.2 * ds.spec.preparation.compaction_speed;
    } else {
      std::snprintf(fig, sizeof fig, "c=%.4f KE/Ee=%.2g lid %.3g m/s load %.3f", solid_fraction(sys, ds.box),
                    m.energy.elastic > 0 ? ke / m.energy.elastic : 0.0, b.lid_velocity, b.lid_force / load);
      at_rest = ke < factor * q.kinetic_ratio * m.energy.elastic && std::abs(b.lid_velocity) < factor * q.lid_speed &&
                std::abs(b.lid_force / load - 1.0) < q.load_tolerance;
    }
    if (sys.comm.root()) progress.update(std::min(1.0, static_cast<double>(s) / static_cast<double>(max_steps)), label, fig);
    if (at_rest) break;
    if (s >= max_steps) {
      progress.finish();
      throw RunError(label + ": not at rest after " + std::to_string(q.max_duration) + " s (" + fig +
                     "); raise direct_shear.equilibrium.max_duration or relax its criteria");
    }
  }
  progress.finish();
  return s;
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
std::int64_t restore_friction(Simulation& sim, const DirectShearScene& ds, double mu_from, double mu_to,
                              double duration, const std::string& label, bool progress_bar) {
  constexpr int stages = 20;
  System& sys = sim.system();
  const auto per_stage = static_cast<std::int64_t>(std::ceil(duration / stages / sys.dt));
  Progress progress(progress_bar && sys.comm.root());
  for (int k = 1; k <= stages; ++k) {
    const double mu = mu_from + (mu_to - mu_from) * k / stages;
    sys.pair_properties = k == stages ? ds.scene.base_interactions : with_grain_friction(ds, mu);
    sys.rebind_laws();
    run_steps(sim, per_stage);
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
  const bool progress_bar = opt.progress_bar;
  const PreparationSpec& p = ds.spec.preparation;
  System sys = ds.scene.system;
  sys.law_names.cohesion = "none";  // prepared dry; the water goes in before the shear
  sys.pair_properties = with_grain_friction(ds, mu);
  sys.rebind_laws();
  const double load = normal_load(ds);
  Simulation sim(std::move(sys), ds.scene.skin);
  sim.watch_stop(opt.stop);
  sim.setup();
  const double factor = ds.spec.equilibrium.compaction_factor;
  char label[96];
  TrialResult r;
  r.trial.friction = mu;
  try {
    std::snprintf(label, sizeof label, "trial %d (friction %.4f): pour", k, mu);
    r.trial.steps = settle(sim, ds, label, progress_bar, Rest::poured, factor);

    lower_lid_onto(sim.system(), ds.box, p.lid_gap);
    set_lid(sim.system(), ds, load / p.compaction_speed);
    sim.setup();
    std::snprintf(label, sizeof label, "trial %d (friction %.4f): load", k, mu);
    r.trial.steps += settle(sim, ds, label, progress_bar, Rest::loaded, factor);

    std::snprintf(label, sizeof label, "trial %d (friction %.4f): restore friction", k, mu);
    r.trial.steps += restore_friction(sim, ds, mu, real_friction(ds), p.friction_ramp, label, progress_bar);

    // Still through the damper: at rest it carries under lid_speed × N / compaction_speed, within the
    // load tolerance, and taking it away while the lid still moves would drop the lid onto the grains.
    std::snprintf(label, sizeof label, "trial %d (friction %.4f): consolidate", k, mu);
    r.trial.steps += settle(sim, ds, label, progress_bar, Rest::loaded, 1.0);
  } catch (const StepFailure& e) {
    fail_with_diagnostic(e, sim, ds, opt);
  }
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

DirectShearSummary run_direct_shear(const DirectShearScene& ds, const DirectShearOptions& opt) {
  check_direct_shear_steps(ds);  // before the preparation: a refused scene writes nothing
  DirectShearSummary summary;
  const auto t0 = std::chrono::steady_clock::now();
  // Rank 0 writes the files; snapshots are written by all ranks together.
  const Comm comm = ds.scene.system.comm;
  const bool root = comm.root();
  if (opt.write_outputs) {
    summary.out_dir = prepare_output_dir(comm, opt.out_dir, ds.scene.name);
    if (root) {
      write_file_atomically(summary.out_dir + "/scene.yaml", ds.scene.text);
      std::fprintf(stderr, "[sable] results go to %s\n", summary.out_dir.c_str());
    }
  }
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
  summary.preparation_friction = prepared.trials.empty() ? 0.0 : prepared.trials.back().friction;

  System sys = std::move(prepared.system);
  // Split the box at mid-height of the sample, then translate the lower half.
  const BoxReadings start = read_box(sys, ds.box);
  place_split(sys, ds.box, 0.5 * start.height);
  const Vec3 v{ds.spec.shear.velocity, 0, 0};
  sys.walls[ds.box.bottom].motion = VelocityProfile::constant(v);
  sys.walls[ds.box.lower_ring].motion = VelocityProfile::constant(v);
  sys.walls[ds.box.upper_ring].motion = VelocityProfile::constant({});
  set_lid(sys, ds, ds.spec.lid_damping);
  if (ds.spec.shear.time_step) sys.dt = *ds.spec.shear.time_step;
  summary.creep_height_change = sys.walls[ds.box.lid].velocity.z * ds.spec.shear.displacement / ds.spec.shear.velocity;
  Simulation sim(std::move(sys), shear_skin(ds));
  sim.watch_stop(opt.stop);
  // Measured on the simulation's system: before it, every rank holds every grain.
  summary.solid_fraction = solid_fraction(sim.system(), ds.box);
  if (root)
    std::fprintf(stderr, "[sable] shear from solid fraction %.4f; the lid still creeps at %.3g m/s (%.3g mm over the shear)\n",
                 summary.solid_fraction, sim.system().walls[ds.box.lid].velocity.z, 1e3 * summary.creep_height_change);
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

  const System& s = sim.system();
  double rho = s.materials[static_cast<std::size_t>(ds.spec.sample.material)].density;
  const double inertial = ds.spec.shear.velocity / ds.spec.shear.band_thickness * std::sqrt(rho / ds.spec.normal_stress);
  const auto n_steps = static_cast<std::int64_t>(std::ceil(ds.spec.shear.displacement / (ds.spec.shear.velocity * s.dt)));
  std::unique_ptr<SeriesWriter> series;
  if (opt.write_outputs && root) series = std::make_unique<SeriesWriter>(summary.out_dir + "/series.csv", shear_columns());
  const double h0 = start.height;
  std::vector<ShearRow> rows;
  auto record = [&]() {
    ShearRow r = shear_row(ds, sim, h0, inertial);
    if (series) series->row(r.values);
    rows.push_back(std::move(r));
  };
  record();
  // `sable check` accepts the pair's stable limit, not the loaded packing's: at 0.6 of the pair
  // limit the study's linear packing shears at half its strength and dilates the wrong way
  // (docs/performance.md, speed against error). Warn, and keep the figure in summary.json.
  summary.packing_step = rows.front().packing_step;
  if (root && s.dt > summary.packing_step)
    std::fprintf(stderr,
                 "[sable] warning: the shear's time step %.3g s is above the loaded packing's stable step %.3g s "
                 "(2/sqrt(2 Z_max k/m), docs/physics.md): its results are not to be trusted; lower "
                 "direct_shear.shear.time_step\n",
                 s.dt, summary.packing_step);
  Progress progress(opt.progress_bar && root);
  const std::int64_t every = ds.scene.output.series_every;
  const auto loop_start = std::chrono::steady_clock::now();
  const PhaseTimer phases_before = sim.timer();
  for (std::int64_t k = 0; k < n_steps;) {  // k: the steps done
    // The steps up to the next row or snapshot in one call (Simulation::advance).
    std::int64_t run = std::min(n_steps - k, every - k % every);
    if (opt.write_outputs && ds.scene.output.snapshot_every > 0)
      run = std::min(run, ds.scene.output.snapshot_every - k % ds.scene.output.snapshot_every);
    try {
      k += sim.advance(run);
    } catch (const StepFailure& e) {
      fail_with_diagnostic(e, sim, ds, here);
    }
    if (sim.stop_requested()) {
      if (series) series->row(shear_row(ds, sim, h0, inertial).values);
      summary.stopped = true;
      if (opt.write_outputs) {
        sim.sync_ghosts();
        summary.last_snapshot = snapshot_path(summary.out_dir, s.step);
        write_snapshot(summary.last_snapshot, s, sim.neighbors(), ds.scene.text);
      }
      if (root) progress.finish();
      return summary;
    }
    if (k % every == 0 || k == n_steps) {
      record();
      const ShearRow& r = rows.back();
      if (!std::isfinite(r.tau)) throw RunError("non-finite shear force at step " + std::to_string(s.step));
      char fig[160];
      std::snprintf(fig, sizeof fig, "dl=%.3f mm tau=%.1f kPa dh=%+.3f mm", 1e3 * r.displacement, 1e-3 * r.tau,
                    1e3 * r.height_change);
      if (root) progress.update(static_cast<double>(k) / static_cast<double>(n_steps), "shear", fig);
    }
    if (opt.write_outputs && ds.scene.output.snapshot_every > 0 && k % ds.scene.output.snapshot_every == 0) {
      sim.sync_ghosts();
      write_snapshot(snapshot_path(summary.out_dir, s.step), s, sim.neighbors(), ds.scene.text);
    }
  }
  if (root) progress.finish();
  summary.shear_loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  summary.shear_phases = sim.timer().since(phases_before);
  summary.shear_phase_spread = phase_spread(s.comm, summary.shear_phases);
  if (opt.write_outputs) {
    sim.sync_ghosts();
    write_snapshot(snapshot_path(summary.out_dir, s.step), s, sim.neighbors(), ds.scene.text);
  }

  double residual = 0.0;
  int n_res = 0;
  for (const auto& r : rows) {
    summary.peak_shear_stress = std::max(summary.peak_shear_stress, r.tau);
    if (r.displacement >= 0.8 * ds.spec.shear.displacement) {
      residual += r.tau;
      ++n_res;
    }
  }
  summary.residual_shear_stress = n_res > 0 ? residual / n_res : 0.0;
  summary.final_height_change = rows.back().height_change;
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

}  // namespace sable
