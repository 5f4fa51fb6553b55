// A scene as read from its file: the initial system, the stages to run and the outputs to write.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sable/scene/particle_generation.hpp"
#include "sable/sim/parallel_settings.hpp"
#include "sable/sim/system.hpp"

namespace sable {

struct StopCondition {
  double duration = 0.0;                         // s, the stage ends at this stage time at the latest
  std::optional<double> kinetic_energy_below;    // J
  std::optional<double> max_speed_below;         // m/s
  std::int64_t check_every = 1000;               // steps between checks of the conditions above
};

struct Stage {
  std::string name;
  StopCondition stop;
  std::optional<PairTable<PairProperties>> interactions;  // replaces the scene's for this stage
  std::map<std::string, WallMotion> wall_motions;          // by wall name
  std::optional<Vec3> gravity;
};

struct OutputSpec {
  std::int64_t series_every = 1000;    // steps
  std::int64_t snapshot_every = 0;     // steps; 0: one snapshot at the end of each stage
};

struct Scene {
  std::string file;           // path of the scene file
  std::string text;           // the scene as run, with every --set applied (YAML)
  std::string name;
  System system;              // initial state, particles placed
  PairTable<PairProperties> base_interactions;
  double skin = 0.0;          // m
  std::vector<Stage> stages;
  OutputSpec output;
  ParallelSettings parallel;  // how the ranks share the work (ignored on one rank)
};

class YamlNode;

// An apparatus section of a scene file (such as direct_shear): read after the materials, laws and
// interactions, before the walls and grains of the file; it adds its own walls, grains and
// protocol. A scene with one has no 'stages', and 'particles' become optional.
struct SceneSection {
  std::string key;
  std::function<void(const YamlNode& section, Scene& scene)> read;
};

// Reads, checks and builds a scene; `overrides` are `key.path=value` strings (CLI --set).
// Throws InputError naming file, line, key and what is allowed.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});
Scene load_scene_text(const std::string& text, const std::string& file, const std::vector<std::string>& overrides = {},
                      const SceneSection* section = nullptr);
// Keys shared by the scene loader and apparatus sections: a material named at n[key] (its index;
// an unknown name fails with the nearest known one), and a diameter distribution ({min, max} or
// one value, m).
int read_material_key(const YamlNode& n, const System& sys, const std::string& key);
SizeDistribution read_diameters(const YamlNode& d);
// The keys of an interactions entry that parametrize cohesion laws (the rest are contact keys).
const std::vector<std::string>& cohesion_interaction_keys();

// Refuses (at n) a run name that could leave results/: empty, over 100 characters, with '..', a
// separator or a control character.
void check_run_name(const YamlNode& n, const std::string& name);
// The text of a scene file; InputError if it cannot be read.
std::string read_scene_file(const std::string& path);
// Throws InputError naming the file unless it is a regular file (a folder, a pipe or a device is
// refused before it is opened: a pipe would block, a device be read without end).
void check_regular_file(const std::string& path, const std::string& what);
// The largest scene file read, in bytes: 64 MiB, or SABLE_SCENE_MAX_MIB MiB.
std::uint64_t scene_size_limit();
// The least memory a grain takes while a run holds it (bytes): its fields and three entries of the
// pair list with their history (half the six contacts of a packing at rest). At load every rank
// holds every grain, so a scene of N grains needs at least N times this on each rank.
std::uint64_t least_bytes_per_grain(const System& sys);
// Refuses (at n, naming the figures) a grain count whose least memory on the ranks of this node
// exceeds available_memory(). Collective over sys.comm.
void check_grain_memory(const YamlNode& n, std::int64_t grains, const System& sys);

// Whether a scene file has a given top-level key (to pick its driver); false if unreadable.
bool scene_has_key(const std::string& path, const std::string& key);
// The same for a scene's text (a snapshot's scene).
bool scene_text_has_key(const std::string& text, const std::string& key);

}  // namespace sable
