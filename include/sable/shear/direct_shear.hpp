// The direct shear test of the study (seed §2): prepare a sample to a target solid fraction by
// altering the inter-grain friction, consolidate it under the normal stress, then translate the
// lower half at constant speed and record τ = T/S, Δh, the fabric and the force network.
#pragma once

#include <csignal>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sable/io/checkpoint.hpp"
#include "sable/io/phase_spread.hpp"
#include "sable/scene/particle_generation.hpp"
#include "sable/scene/scene.hpp"
#include "sable/shear/split_box.hpp"
#include "sable/sim/phase_timer.hpp"
#include "sable/sim/simulation.hpp"

namespace sable {

struct SampleSpec {
  std::int64_t count = 3600;                 // seed §2.2
  int material = 0;
  SizeDistribution diameter{2.9e-3, 3.1e-3};  // m, 3.0 ± 0.1 mm (seed §2.2)
  std::uint64_t seed = 1;
};

// When is a packing at rest: translational kinetic energy below `kinetic_ratio` × elastic energy, the lid
// slower than `lid_speed` and carrying the load within `load_tolerance`; checked every
// `check_every` steps, for at most `max_duration` (then the run stops with an error). The
// loading with the altered friction only needs to end: it stops at `compaction_factor` times
// the speed and energy criteria; the consolidation with the real friction meets them as given.
// (The pour before the loading ends on the grains' speed alone: direct_shear.cpp, Rest::poured.)
// With eq. 7 a loaded packing creeps (no static friction): the lid speed left at the start of the
// shear is reported, with the height change it would make over the whole shear.
struct Equilibrium {
  double kinetic_ratio = 1e-4;
  double lid_speed = 1e-4;      // m/s
  double load_tolerance = 0.01;  // relative
  std::int64_t check_every = 1000;
  double max_duration = 1.0;    // s
  double compaction_factor = 10.0;
};

struct PreparationSpec {
  std::optional<double> target_solid_fraction;  // none: prepare with `friction` as given
  std::optional<double> friction;               // grain–grain friction while pouring and loading. Without a
                                                // target: the one used (default: the real one); with one:
                                                // the search's first try
  double max_friction = 1.0;                    // loosest end of the search
  double tolerance = 0.001;                     // on the solid fraction
  int max_trials = 10;
  double compaction_speed = 0.05;               // m/s, the lid's top speed while σ compacts the poured grains
  double lid_gap = 0.5e-3;                      // m, above the highest poured grain when the lid comes down
  double friction_ramp = 0.02;                  // s, over which the real friction returns under σ
  std::string cache_dir = "results/samples";    // prepared samples, reused by every shear run
};

struct ShearSpec {
  double velocity = 0.02;          // m/s, V_shear; I ≈ 3e-4 at 120 kPa (physics.md, inertial number)
  double displacement = 6.0e-3;    // m, δℓ at the end of the test (seed Figure 2)
  bool corrected_area = false;     // τ over the discs' overlap instead of the nominal section
  double band_thickness = 10.0;    // grain diameters, for the inertial number (GDR MiDi 2004)
  std::optional<double> inertial_number;  // I the velocity was derived from (key shear.inertial_number)
  // The lid held at its height through the shear (constant volume) instead of carrying σ: the
  // series' lid_stress is then the normal stress the sample bears.
  bool constant_volume = false;
  std::optional<double> time_step; // s, of the shear stage; none: the scene's (the preparation's)
  std::optional<double> skin;      // m, Verlet skin of the shear stage; none: the scene's
};

// A wet sample: the water put into liquid bridges once the sample is prepared (sim/wetting.hpp).
struct WettingSpec {
  std::optional<double> water;  // m³ in all; none: dry (3 ml in the study's wet samples, seed §2.2)
};

struct DirectShearSpec {
  SplitBoxSpec box;
  SampleSpec sample;
  double normal_stress = 120e3;  // Pa, σ (seed Figures 2–6)
  double lid_mass = 0.1;         // kg
  double lid_damping = 0.0;      // N s/m during consolidation and shear (a damper would add to N)
  PreparationSpec preparation;
  Equilibrium equilibrium;
  WettingSpec wetting;
  ShearSpec shear;
};

// A scene with a direct_shear section: the base scene (materials, laws, interactions, time step,
// output) with the box's walls and the loose grains added, and the test's parameters.
struct DirectShearScene {
  Scene scene;
  DirectShearSpec spec;
  SplitBox box;
  std::string preparation_key;  // digest of everything that shapes the prepared sample
};

DirectShearScene load_direct_shear(const std::string& path, const std::vector<std::string>& overrides = {});
DirectShearScene load_direct_shear_text(const std::string& text, const std::string& file,
                                        const std::vector<std::string>& overrides = {});

struct PreparationTrial {
  double friction = 0.0;        // grain–grain friction while compacting
  double solid_fraction = 0.0;  // after restoring the real friction, at rest under σ
  std::int64_t steps = 0;
};

struct PreparedSample {
  System system;  // at rest under σ, halves aligned, real friction
  std::vector<PreparationTrial> trials;
  bool from_cache = false;
  std::string file;  // where it is cached
};

struct DirectShearOptions {
  std::string out_dir;         // "" → results/<scene name>[-N]
  bool progress_bar = false;
  bool write_outputs = true;   // false: in memory (tests)
  bool use_cache = true;       // read and write prepared samples
  // Set by a signal handler: stop after the current step (app/stop_signals.hpp).
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct DirectShearSummary {
  std::string out_dir;
  // Stopped on request (a signal) before the end: the series so far is written, summary.json is
  // not. Stopped in the shear, last_snapshot is the checkpoint to continue from (sable run
  // --restart); stopped in the preparation, none (a rerun prepares the same sample, or reads it
  // from the cache).
  bool stopped = false;
  std::string last_snapshot;
  double peak_shear_stress = 0.0;      // Pa
  double residual_shear_stress = 0.0;  // Pa, mean over the last 20 % of the displacement
  double final_height_change = 0.0;    // m
  double solid_fraction = 0.0;         // at the start of the shear
  double creep_height_change = 0.0;    // m, lid speed at the start of the shear × shear duration
  double preparation_friction = 0.0;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double packing_step = 0.0;  // s, stable step of the loaded packing when the shear starts (measure.hpp)
  // The shear's stepping loop (with its series rows) and the time of each phase in it, on this rank.
  double shear_loop_seconds = 0.0;
  PhaseTimer shear_phases;
  PhaseSpread shear_phase_spread;  // the same over the ranks
};

// The search for the preparation friction that gives a target solid fraction. The solid fraction
// falls as the friction rises; the search tries start_friction, then the end of [0, max_friction]
// that brackets the target, then regula falsi with the Illinois correction. solid_fraction_of(μ)
// prepares a sample; returns the index of the call that hit the target within tolerance.
// InputError (naming `where` and the reachable range) if the target lies beyond both ends,
// RunError if max_trials pass without a hit.
std::size_t search_preparation_friction(double target, double tolerance, int max_trials, double start_friction,
                                        double max_friction, const std::function<double(double)>& solid_fraction_of,
                                        const std::string& where);

// Prepares (or reads from the cache) the sample of a scene.
PreparedSample prepare_sample(const DirectShearScene& ds, const DirectShearOptions& opt);

// Prepares, then shears; writes series.csv, preparation.csv, snapshots and scene.yaml.
DirectShearSummary run_direct_shear(const DirectShearScene& ds, const DirectShearOptions& opt);
// Whether a snapshot is one of a direct shear run (its scene has a direct_shear section).
bool is_direct_shear_checkpoint(const Checkpoint& cp);
// Continues the shear a snapshot of it was taken of (every snapshot of the shear is a
// checkpoint), on any number of ranks and threads, to the bits of the run never stopped: the
// series from the restart on, the final snapshot and a summary.json over the whole shear, in a
// new folder. The scene is the snapshot's own unless one is given, which must then be the same.
DirectShearSummary resume_direct_shear(Checkpoint&& cp, const std::string& scene_file, const DirectShearOptions& opt);

// The scene's time step and the shear's own against the packing's stable limit: what
// run_direct_shear refuses first, and `sable check` with it.
void check_direct_shear_steps(const DirectShearScene& ds);

}  // namespace sable
