// Reads the direct_shear section of a scene file and builds the box and the loose sample.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "sable/scene/yaml_reader.hpp"
#include "sable/shear/direct_shear.hpp"

namespace sable {

namespace {

// FNV-1a, 64 bits: a digest that is the same on every platform.
std::string digest(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void read_spec(const YamlNode& n, const System& sys, DirectShearSpec& spec) {
  n.allow_keys({"box", "sample", "normal_stress", "lid", "preparation", "equilibrium", "wetting", "shear"});
  if (auto b = n.find("box")) {
    b->allow_keys({"diameter", "height", "ring_thickness", "split_gap", "material"});
    spec.box.diameter = b->number("diameter", spec.box.diameter, Range::positive());
    spec.box.height = b->number("height", spec.box.height, Range::positive());
    spec.box.ring_thickness = b->number("ring_thickness", spec.box.ring_thickness, Range::positive());
    spec.box.split_gap = b->number("split_gap", spec.box.split_gap, Range::non_negative());
    spec.box.material = read_material_key(*b, sys, "material");
  } else {
    n.child("box");  // required: names the wall material
  }
  const YamlNode s = n.child("sample");
  s.allow_keys({"count", "material", "diameter", "seed"});
  spec.sample.count = s.integer("count", spec.sample.count, 1, 100'000'000);
  check_grain_memory(s.has("count") ? s.child("count") : s, spec.sample.count, sys);
  spec.sample.material = read_material_key(s, sys, "material");
  if (auto d = s.find("diameter")) spec.sample.diameter = read_diameters(*d);
  spec.sample.seed = static_cast<std::uint64_t>(s.integer("seed", 1, 0, std::int64_t{1} << 53));
  spec.normal_stress = n.number("normal_stress", spec.normal_stress, Range::positive());
  if (auto l = n.find("lid")) {
    l->allow_keys({"mass", "damping"});
    spec.lid_mass = l->number("mass", spec.lid_mass, Range::positive());
    spec.lid_damping = l->number("damping", spec.lid_damping, Range::non_negative());
  }
  if (auto p = n.find("preparation")) {
    p->allow_keys({"target_solid_fraction", "friction", "max_friction", "tolerance", "max_trials", "compaction_speed",
                   "lid_gap", "friction_ramp", "cache"});
    // Random close packing of equal spheres is ≈ 0.64 (Scott & Kilgour 1969); a box's walls lower it.
    // `none` (as with no key): prepare once with `friction`, as for another σ with the same protocol.
    if (auto t = p->find("target_solid_fraction"); t && !(t->is_scalar() && t->as_string() == "none"))
      spec.preparation.target_solid_fraction = t->as_number(Range{0.0, 0.64, true, false});
    if (p->has("friction")) spec.preparation.friction = p->number("friction", Range::non_negative());
    spec.preparation.max_friction = p->number("max_friction", spec.preparation.max_friction, Range{0.0, 10.0, true, false});
    spec.preparation.tolerance = p->number("tolerance", spec.preparation.tolerance, Range{0.0, 0.05, true, false});
    spec.preparation.max_trials = static_cast<int>(p->integer("max_trials", spec.preparation.max_trials, 2, 100));
    spec.preparation.compaction_speed =
        p->number("compaction_speed", spec.preparation.compaction_speed, Range{0.0, 10.0, true, false});
    spec.preparation.lid_gap = p->number("lid_gap", spec.preparation.lid_gap, Range::non_negative());
    spec.preparation.friction_ramp = p->number("friction_ramp", spec.preparation.friction_ramp, Range::non_negative());
    spec.preparation.cache_dir = p->string("cache", spec.preparation.cache_dir);
  }
  if (auto e = n.find("equilibrium")) {
    e->allow_keys({"kinetic_ratio", "lid_speed", "load_tolerance", "check_every", "max_duration", "compaction_factor"});
    auto& q = spec.equilibrium;
    q.kinetic_ratio = e->number("kinetic_ratio", q.kinetic_ratio, Range{0.0, 1.0, true, false});
    q.lid_speed = e->number("lid_speed", q.lid_speed, Range::positive());
    q.load_tolerance = e->number("load_tolerance", q.load_tolerance, Range{0.0, 1.0, true, false});
    q.check_every = e->integer("check_every", q.check_every, 1, std::int64_t{1} << 40);
    q.max_duration = e->number("max_duration", q.max_duration, Range::positive());
    q.compaction_factor = e->number("compaction_factor", q.compaction_factor, Range{1.0, 1e6, false, false});
  }
  if (auto w = n.find("wetting")) {
    w->allow_keys({"water"});
    spec.wetting.water = w->number("water", Range::positive());
  }
  if (auto sh = n.find("shear")) {
    sh->allow_keys({"velocity", "inertial_number", "displacement", "corrected_area", "band_thickness", "time_step", "skin",
                    "constant_volume"});
    // At most the scene's (already checked against the stability limit): the same sample sheared finer.
    // Finer than the preparation's for convergence, or coarser for speed (up to the stable limit,
    // checked when the shear starts: the speed-against-error study of docs/performance.md).
    if (sh->has("time_step")) spec.shear.time_step = sh->number("time_step", Range::positive());
    // The shear's own Verlet skin (the sample, prepared with the scene's, is the same): the skin
    // axis of the speed-against-error study. At most the largest grain's diameter, as any skin
    // beyond only lengthens the lists.
    if (sh->has("skin")) spec.shear.skin = sh->number("skin", Range{0.0, spec.sample.diameter.max_diameter, true, false});
    spec.shear.velocity = sh->number("velocity", spec.shear.velocity, Range{0.0, 10.0, true, false});
    spec.shear.displacement = sh->number("displacement", spec.shear.displacement, Range::positive());
    spec.shear.corrected_area = sh->boolean("corrected_area", spec.shear.corrected_area);
    spec.shear.constant_volume = sh->boolean("constant_volume", spec.shear.constant_volume);
    spec.shear.band_thickness = sh->number("band_thickness", spec.shear.band_thickness, Range::positive());
    // The speed from the inertial number I = V/(band) √(ρ/σ) (GDR MiDi 2004), for a quasi-static
    // shear at another grain size or normal stress: V = I band √(σ/ρ).
    if (sh->has("inertial_number")) {
      const YamlNode i = sh->child("inertial_number");
      const double inertial = i.as_number(Range{0.0, 0.1, true, false});
      if (sh->has("velocity")) i.fail("give velocity or inertial_number, not both");
      const double rho = sys.materials[static_cast<std::size_t>(spec.sample.material)].density;
      const double v = inertial * spec.shear.band_thickness * std::sqrt(spec.normal_stress / rho);
      if (!(v > 0.0 && v <= 10.0)) {
        char b[200];
        std::snprintf(b, sizeof b, "gives a shear velocity of %.3g m/s (band_thickness x sqrt(normal_stress / density)); "
                                   "allowed (0, 10] m/s", v);
        i.fail(b);
      }
      spec.shear.velocity = v;
      spec.shear.inertial_number = inertial;
    }
  }
  if (spec.shear.displacement >= spec.box.ring_thickness)
    n.child("shear").child("displacement").fail("must be below box.ring_thickness (" +
                                                std::to_string(spec.box.ring_thickness) +
                                                " m): grains would slip past the rings");
}

// The shear's and each equilibrium's step counts, from the durations and speeds: refused past
// 1e12 steps (weeks at 1e6 steps a second), before anything runs, so that `sable check` says so.
void refuse_endless_phases(const YamlNode& n, const DirectShearSpec& spec, double scene_dt) {
  const double dt = spec.shear.time_step ? *spec.shear.time_step : scene_dt;
  refuse_endless_phase(n.child("shear"), spec.shear.displacement / (spec.shear.velocity * dt),
                       "displacement / (velocity x time step)", " (raise the velocity or the time step)");
  refuse_endless_phase(n.child("equilibrium").child("max_duration"), spec.equilibrium.max_duration / scene_dt,
                       "max_duration / time_step");
}

// The loose sample: grains placed at random, without overlap, in the box below the lid, at about
// a third of the final solid fraction so that the search for them is quick.
SplitBox build_box_and_gas(const YamlNode& n, const DirectShearSpec& spec, System& sys) {
  const double r_max = 0.5 * spec.sample.diameter.max_diameter;
  const double R = 0.5 * spec.box.diameter;
  if (R < 2.0 * r_max) n.child("box").fail("diameter must exceed two grain diameters");
  // A grain's volume: from the mean diameter for a {min, max} range (what the prepared samples of
  // the shipped scenes, cached under keys that do not hold this rule, were made with), from the
  // mean d³ for a sieve curve, whose mean diameter says little of its volume.
  const SizeDistribution& sizes = spec.sample.diameter;
  const double d_mean = 0.5 * (sizes.min_diameter + sizes.max_diameter);
  const double grain_volume =
      std::numbers::pi / 6.0 * (sizes.passing.empty() ? d_mean * d_mean * d_mean : mean_cube_diameter(sizes));
  const double gas_height = spec.sample.count * grain_volume / (0.25 * std::numbers::pi * R * R) + 2.0 * r_max;
  if (gas_height > spec.box.height - r_max)
    n.child("box").fail("height " + std::to_string(spec.box.height) + " m is too low for the loose sample of " +
                        std::to_string(spec.sample.count) + " grains; allowed: at least " +
                        std::to_string(gas_height + r_max) + " m");
  const SplitBox box = add_split_box(sys, spec.box, gas_height);
  // Grains keep 1 µm off the walls so that none starts in contact.
  const CylinderRegion region{{0, 0, 1e-6}, R - 1e-6, gas_height - 2e-6};
  const auto placed = generate_spheres(region, spec.sample.diameter, spec.sample.count, spec.sample.seed, 4000,
                                       n.file() + ": " + n.path() + ".sample");
  const double density = sys.materials[static_cast<std::size_t>(spec.sample.material)].density;
  for (const auto& g : placed)
    sys.particles.add(static_cast<std::int64_t>(sys.particles.size()), spec.sample.material, g.radius, density,
                      g.position);
  const double t = spec.box.ring_thickness;
  sys.domain_lo = {-R - t, -R - t, -t};
  sys.domain_hi = {R + t + spec.shear.displacement, R + t, spec.box.height + t};
  return box;
}

}  // namespace

DirectShearScene load_direct_shear_text(const std::string& text, const std::string& file,
                                        const std::vector<std::string>& overrides) {
  DirectShearScene ds;
  SceneSection section{"direct_shear", [&](const YamlNode& n, Scene& scene) {
                         read_spec(n, scene.system, ds.spec);
                         refuse_endless_phases(n, ds.spec, scene.system.dt);
                         ds.box = build_box_and_gas(n, ds.spec, scene.system);
                         // The sample depends on everything but the cohesion, the wetting, the shear and
                         // the outputs: it is prepared dry, so dry and wet tests start from the same packing.
                         const YAML::Node whole = YAML::Load(scene.text);
                         YAML::Node key;
                         for (const char* k : {"materials", "laws", "interactions", "time_step", "skin", "gravity"})
                           if (whole[k]) key[k] = YAML::Clone(whole[k]);
                         if (key["laws"] && key["laws"].IsMap()) key["laws"].remove("cohesion");
                         if (key["interactions"] && key["interactions"].IsSequence())
                           for (auto entry : key["interactions"])
                             if (entry.IsMap())
                               for (const auto& c : cohesion_interaction_keys()) entry.remove(c);
                         key["direct_shear"] = YAML::Clone(n.raw());
                         key["direct_shear"].remove("shear");
                         key["direct_shear"].remove("wetting");  // water goes in after the preparation
                         if (key["direct_shear"]["preparation"]) key["direct_shear"]["preparation"].remove("cache");
                         YAML::Emitter e;
                         e << key;
                         ds.preparation_key = digest(e.c_str());
                       }};
  Scene scene = load_scene_text(text, file, overrides, &section);
  ds.scene = std::move(scene);
  return ds;
}

DirectShearScene load_direct_shear(const std::string& path, const std::vector<std::string>& overrides) {
  return load_direct_shear_text(read_scene_file(path), path, overrides);
}

}  // namespace sable
