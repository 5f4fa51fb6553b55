#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "sable/core/available_memory.hpp"
#include "sable/laws/law_registry.hpp"
#include "sable/scene/particle_generation.hpp"
#include "sable/scene/scene.hpp"
#include "sable/scene/yaml_reader.hpp"

namespace sable {

namespace {

Material read_material(const YamlNode& n, const std::string& name) {
  n.allow_keys({"density", "young", "poisson"});
  Material m;
  m.name = name;
  m.density = n.number("density", Range::positive());
  m.young = n.number("young", Range::positive());
  m.poisson = n.number("poisson", Range{-1.0, 0.5, true, true});
  return m;
}

// Applies the keys of one interactions entry to a pair record: every law's parameters, from their
// schema (laws/law_parameter.hpp).
void read_pair_keys(const YamlNode& n, PairProperties& p) {
  for (const LawParameter& q : law_parameters()) {
    const std::string key(q.key);
    if (q.number) {
      p.*q.number = n.number(key, p.*q.number, q.range);
    } else if (q.word_true.empty()) {
      p.*q.flag = n.boolean(key, p.*q.flag);
    } else if (auto w = n.find(key)) {
      const std::string word = w->as_string();
      if (word != q.word_false && word != q.word_true)
        w->fail("unknown '" + word + "' (allowed: " + std::string(q.word_false) + ", " + std::string(q.word_true) + ")");
      p.*q.flag = word == q.word_true;
    }
  }
}

}  // namespace

const std::vector<std::string>& cohesion_interaction_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const LawParameter& q : cohesion_law_parameters()) k.emplace_back(q.key);
    return k;
  }();
  return keys;
}

namespace {

// Reads a list of interactions entries on top of `table` (materials: [a, b] or materials: all).
void read_interactions(const YamlNode& list, const System& sys, std::vector<PairProperties>& table) {
  list.expect_sequence();
  const std::size_t nm = sys.materials.size();
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YamlNode e = list.at(k);
    std::vector<std::string> keys = {"materials"};
    for (const LawParameter& q : law_parameters()) keys.emplace_back(q.key);
    e.allow_keys(keys);
    const YamlNode mats = e.child("materials");
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    if (mats.is_scalar() && mats.as_string() == "all") {
      for (std::size_t a = 0; a < nm; ++a)
        for (std::size_t b = 0; b < nm; ++b) pairs.emplace_back(a, b);
    } else {
      if (!mats.is_sequence() || mats.size() != 2) mats.fail("expected [material, material] or 'all'");
      int idx[2];
      for (std::size_t s = 0; s < 2; ++s) {
        const auto name = mats.at(s).as_string();
        idx[s] = sys.material_index(name);
        if (idx[s] < 0) {
          std::vector<std::string> names;
          for (const auto& m : sys.materials) names.push_back(m.name);
          mats.at(s).fail("unknown material '" + name + "'; did you mean '" + nearest(name, names) + "'?");
        }
      }
      pairs.emplace_back(idx[0], idx[1]);
      pairs.emplace_back(idx[1], idx[0]);
    }
    for (const auto& [a, b] : pairs) read_pair_keys(e, table[a * nm + b]);
  }
}

Vec3 unit(const YamlNode& n, const std::string& key) {
  const Vec3 v = n.vec3(key);
  const double l = norm(v);
  if (!(l > 0.0)) n.child(key).fail("expected a non-zero direction");
  return (1.0 / l) * v;
}

WallMotion read_motion(const YamlNode& n) {
  if (n.is_scalar()) {
    if (n.as_string() == "fixed") return VelocityProfile::constant({});
    n.fail("expected 'fixed' or a mapping with one of velocity, profile, load");
  }
  n.allow_keys({"velocity", "profile", "load"});
  if (n.keys().size() != 1) n.fail("give exactly one of velocity, profile, load");
  if (n.has("velocity")) return VelocityProfile::constant(n.vec3("velocity"));
  if (n.has("profile")) {
    const YamlNode prof = n.child("profile");
    prof.expect_sequence();
    if (prof.size() == 0) prof.fail("expected at least one knot [t, vx, vy, vz]");
    VelocityProfile v;
    for (std::size_t k = 0; k < prof.size(); ++k) {
      const YamlNode knot = prof.at(k);
      if (!knot.is_sequence() || knot.size() != 4) knot.fail("expected a knot [t, vx, vy, vz] (s, m/s)");
      const double t = knot.at(0).as_number(Range::non_negative());
      if (!v.times.empty() && t <= v.times.back()) knot.fail("knot times must increase");
      v.times.push_back(t);
      v.values.push_back({knot.at(1).as_number(), knot.at(2).as_number(), knot.at(3).as_number()});
    }
    return v;
  }
  const YamlNode l = n.child("load");
  l.allow_keys({"force", "axis", "mass", "damping"});
  return LoadControl{unit(l, "axis"), l.number("force", Range::any()), l.number("mass", Range::positive()),
                     l.number("damping", 0.0, Range::non_negative())};
}

Wall read_wall(const YamlNode& n, const System& sys) {
  n.allow_keys({"name", "material", "plane", "cylinder", "motion"});
  Wall w;
  w.name = n.string("name");
  w.material = read_material_key(n, sys, "material");
  if (n.has("plane") == n.has("cylinder")) n.fail("give exactly one shape: plane or cylinder");
  if (n.has("plane")) {
    const YamlNode p = n.child("plane");
    p.allow_keys({"point", "normal"});
    w.shape = Plane{p.vec3("point"), unit(p, "normal")};
  } else {
    const YamlNode c = n.child("cylinder");
    c.allow_keys({"point", "axis", "radius", "from", "to", "thickness"});
    Cylinder cyl{c.vec3("point"), unit(c, "axis"), c.number("radius", Range::positive()), c.number("from", Range::any()),
                 c.number("to", Range::any()), 0.0};
    cyl.thickness = c.number("thickness", 0.25 * cyl.radius, Range::positive());
    if (cyl.hi <= cyl.lo) c.child("to").fail("must be greater than 'from'");
    w.shape = cyl;
  }
  if (auto m = n.find("motion")) w.motion = read_motion(*m);
  return w;
}

Region read_region(const YamlNode& n) {
  n.allow_keys({"box", "cylinder"});
  if (n.has("box") == n.has("cylinder")) n.fail("give exactly one region: box or cylinder");
  if (n.has("box")) {
    const YamlNode b = n.child("box");
    b.allow_keys({"min", "max"});
    BoxRegion r{b.vec3("min"), b.vec3("max")};
    if (!(r.hi.x > r.lo.x && r.hi.y > r.lo.y && r.hi.z > r.lo.z)) b.fail("max must exceed min in x, y and z");
    return r;
  }
  const YamlNode c = n.child("cylinder");
  c.allow_keys({"base", "radius", "height"});
  return CylinderRegion{c.vec3("base"), c.number("radius", Range::positive()), c.number("height", Range::positive())};
}

void add_grain(System& sys, std::int32_t mat, double r, const Vec3& x, const Vec3& v, const Vec3& w) {
  const auto gid = static_cast<std::int64_t>(sys.particles.size());
  sys.particles.add(gid, mat, r, sys.materials[static_cast<std::size_t>(mat)].density, x, v, w);
}

void read_particles(const YamlNode& list, System& sys, const std::string& scene_dir) {
  list.expect_sequence();
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YamlNode e = list.at(k);
    e.allow_keys({"generate", "grains", "file"});
    if (e.keys().size() != 1) e.fail("give exactly one of generate, grains, file");
    if (auto g = e.find("generate")) {
      g->allow_keys({"count", "material", "diameter", "region", "seed", "attempts", "velocity"});
      const auto count = g->integer("count", 0, 1, 100'000'000);
      check_grain_memory(g->child("count"), static_cast<std::int64_t>(sys.particles.size()) + count, sys);
      const int mat = read_material_key(*g, sys, "material");
      const SizeDistribution sizes = read_diameters(g->child("diameter"));
      const Region region = read_region(g->child("region"));
      const auto seed = static_cast<std::uint64_t>(g->integer("seed", 1, 0, std::int64_t{1} << 53));
      const int attempts = static_cast<int>(g->integer("attempts", 2000, 1, 1'000'000));
      const Vec3 v = g->vec3("velocity", {});
      for (const auto& s : generate_spheres(region, sizes, count, seed, attempts, g->file() + ": " + g->path()))
        add_grain(sys, mat, s.radius, s.position, v, {});
    } else if (auto gl = e.find("grains")) {
      gl->expect_sequence();
      for (std::size_t q = 0; q < gl->size(); ++q) {
        const YamlNode p = gl->at(q);
        p.allow_keys({"position", "radius", "material", "velocity", "angular_velocity"});
        add_grain(sys, read_material_key(p, sys, "material"), p.number("radius", Range::positive()), p.vec3("position"),
                  p.vec3("velocity", {}), p.vec3("angular_velocity", {}));
      }
    } else {
      const YamlNode f = e.child("file");
      f.allow_keys({"path", "material"});
      const int mat = read_material_key(f, sys, "material");
      std::string path = f.string("path");
      if (!path.empty() && path[0] != '/') path = scene_dir + "/" + path;
      try {
        check_regular_file(path, "the particle file");
      } catch (const InputError& e) {
        f.child("path").fail(e.what());
      }
      std::ifstream in(path);
      if (!in) f.child("path").fail("cannot open '" + path + "'");
      std::string line;
      int line_no = 0;
      while (std::getline(in, line)) {
        ++line_no;
        if (line.empty() || line[0] == '#' || line.find_first_of("0123456789-.") != 0) continue;  // header, comments
        for (auto& ch : line)
          if (ch == ',') ch = ' ';
        std::istringstream ls(line);
        double x, y, z, r;
        if (!(ls >> x >> y >> z >> r) || !(r > 0.0))
          throw InputError(path + ":" + std::to_string(line_no) + ": expected x y z radius (m), radius > 0");
        add_grain(sys, mat, r, {x, y, z}, {}, {});
      }
    }
  }
}

// The first pair of grains (in grain order) overlapping by more than 1 % of the smaller radius:
// binned in cubes of the largest diameter, each grain compared with the 27 cubes around it.
std::optional<std::pair<std::size_t, std::size_t>> deep_initial_overlap(const ParticleStore& p) {
  double r_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) r_max = std::max(r_max, p.radius[i]);
  const double h = 2.0 * r_max;
  auto cell = [h](double v) { return static_cast<std::int64_t>(std::floor(v / h)); };
  // Cell coordinates packed into one key (21 bits each: ±1e6 cells per axis).
  auto key = [](std::int64_t a, std::int64_t b, std::int64_t c) {
    constexpr std::int64_t m = (std::int64_t{1} << 21) - 1;
    return ((a & m) << 42) | ((b & m) << 21) | (c & m);
  };
  std::vector<std::pair<std::int64_t, std::size_t>> bins(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    bins[i] = {key(cell(p.position[i].x), cell(p.position[i].y), cell(p.position[i].z)), i};
  std::sort(bins.begin(), bins.end());
  std::optional<std::pair<std::size_t, std::size_t>> first;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position[i];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::int64_t k = key(cell(x.x) + dx, cell(x.y) + dy, cell(x.z) + dz);
          auto it = std::lower_bound(bins.begin(), bins.end(), std::pair<std::int64_t, std::size_t>{k, 0});
          for (; it != bins.end() && it->first == k; ++it) {
            const std::size_t j = it->second;
            if (j <= i) continue;
            const double overlap = p.radius[i] + p.radius[j] - norm(p.position[j] - x);
            if (overlap > 0.01 * std::min(p.radius[i], p.radius[j]) && (!first || std::pair{i, j} < *first))
              first = std::pair{i, j};
          }
        }
    if (first) return first;
  }
  return first;
}

// Grains must start inside the walls and apart from each other (up to 1 % of their radius) and
// inside the domain.
void check_initial_placement(const System& sys, const std::string& file) {
  const auto& p = sys.particles;
  if (p.size() == 0) throw InputError(file + ": key 'particles': the scene has no grains (empty sample)");
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position[i];
    if (!sys.in_domain(x)) {
      std::ostringstream m;
      m << file << ": key 'particles': grain " << p.id[i] << " at (" << x.x << ", " << x.y << ", " << x.z
        << ") m is outside the domain";
      throw InputError(m.str());
    }
    for (const auto& w : sys.walls) {
      const auto c = wall_contact(w.shape, w.displacement, x, p.radius[i]);
      if (c.active && c.gap < -0.01 * p.radius[i]) {
        std::ostringstream m;
        m << file << ": key 'particles': grain " << p.id[i] << " at (" << x.x << ", " << x.y << ", " << x.z
          << ") m overlaps wall '" << w.name << "' by " << -c.gap << " m (allowed: 1% of its radius); generate the"
          << " grains inside the walls";
        throw InputError(m.str());
      }
    }
  }
  if (const auto pair = deep_initial_overlap(p)) {
    const auto [i, j] = *pair;
    std::ostringstream m;
    m << file << ": key 'particles': grains " << p.id[i] << " at (" << p.position[i].x << ", " << p.position[i].y
      << ", " << p.position[i].z << ") m and " << p.id[j] << " at (" << p.position[j].x << ", " << p.position[j].y
      << ", " << p.position[j].z << ") m overlap by "
      << p.radius[i] + p.radius[j] - norm(p.position[j] - p.position[i])
      << " m (allowed: 1% of the smaller radius); place them apart";
    throw InputError(m.str());
  }
}

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

}  // namespace

void check_run_name(const YamlNode& n, const std::string& name) {
  // The name becomes a folder under results/: a separator or '..' would write elsewhere.
  if (name.empty() || name.size() > 100) n.fail("a run name has 1 to 100 characters");
  if (name == "." || name == ".." || name.find("..") != std::string::npos)
    n.fail("a run name may not contain '..' (it names a folder under results/)");
  for (const char c : name)
    if (c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20)
      n.fail("a run name may not contain '/', '\\' or control characters (it names a folder under results/)");
}

std::string read_scene_file(const std::string& path) {
  check_regular_file(path, "the scene file");
  const std::uint64_t limit = scene_size_limit();
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > limit)
    throw InputError(path + ": the scene file has " + std::to_string(bytes) + " bytes, more than the limit of " +
                     std::to_string(limit) + " (SABLE_SCENE_MAX_MIB raises it)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the scene file");
  std::string text(static_cast<std::size_t>(ec ? 0 : bytes), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

void check_regular_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || st.type() == std::filesystem::file_type::not_found) throw InputError(path + ": cannot open " + what + " (no such file)");
  if (st.type() == std::filesystem::file_type::directory) throw InputError(path + ": " + what + " is a folder, not a file");
  if (st.type() != std::filesystem::file_type::regular)
    throw InputError(path + ": " + what + " is not a regular file (a pipe, device or socket is not read)");
}

std::uint64_t least_bytes_per_grain(const System& sys) {
  const std::uint64_t entry = sizeof(std::uint32_t) + sizeof(double) * static_cast<std::uint64_t>(sys.laws.pair_history_width());
  return ParticleStore::bytes_per_grain() + 3 * entry;
}

void check_grain_memory(const YamlNode& n, std::int64_t grains, const System& sys) {
  const int ranks = sys.comm.ranks_on_node();
  const std::optional<std::uint64_t> room = available_memory();
  if (!room) return;
  const std::uint64_t grain_bytes = least_bytes_per_grain(sys);
  const double need = static_cast<double>(grains) * static_cast<double>(grain_bytes) * ranks;
  if (need <= static_cast<double>(*room)) return;
  auto size = [](double bytes) {
    char t[32];
    if (bytes < double(1ULL << 30)) std::snprintf(t, sizeof t, "%.3g MiB", bytes / double(1ULL << 20));
    else std::snprintf(t, sizeof t, "%.3g GiB", bytes / double(1ULL << 30));
    return std::string(t);
  };
  char b[320];
  std::snprintf(b, sizeof b,
                "%lld grains need at least %s on this node (%llu bytes a grain on each of its %d rank%s while the "
                "scene loads), more than the %s available (SABLE_MEMORY_MIB overrides); fewer grains, or fewer ranks "
                "a node",
                static_cast<long long>(grains), size(need).c_str(),
                static_cast<unsigned long long>(grain_bytes), ranks, ranks == 1 ? "" : "s",
                size(static_cast<double>(*room)).c_str());
  n.fail(b);
}

std::uint64_t scene_size_limit() {
  constexpr std::uint64_t kDefaultMiB = 64;
  const char* v = std::getenv("SABLE_SCENE_MAX_MIB");
  if (v == nullptr || *v == '\0') return kDefaultMiB << 20;
  char* end = nullptr;
  const unsigned long long mib = std::strtoull(v, &end, 10);
  if (*end != '\0' || mib == 0 || mib > (1ull << 20))
    throw InputError(std::string("SABLE_SCENE_MAX_MIB=") + v + ": expected a whole number of MiB in [1, 1048576]");
  return static_cast<std::uint64_t>(mib) << 20;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  return load_scene_text(read_scene_file(path), path, overrides);
}

int read_material_key(const YamlNode& n, const System& sys, const std::string& key) {
  const YamlNode m = n.child(key);
  const auto name = m.as_string();
  const int idx = sys.material_index(name);
  if (idx < 0) {
    std::vector<std::string> names;
    for (const auto& mat : sys.materials) names.push_back(mat.name);
    m.fail("unknown material '" + name + "'; did you mean '" + nearest(name, names) + "'?");
  }
  return idx;
}

SizeDistribution read_diameters(const YamlNode& d) {
  SizeDistribution sizes;
  if (d.is_scalar()) {
    sizes.min_diameter = sizes.max_diameter = d.as_number(Range::positive());
  } else if (const auto curve = d.find("passing")) {
    d.allow_keys({"passing"});
    curve->expect_sequence();
    if (curve->size() < 2) curve->fail("a sieve curve needs at least 2 points [diameter, mass fraction passing]");
    for (std::size_t k = 0; k < curve->size(); ++k) {
      const YamlNode point = curve->at(k);
      point.expect_sequence();
      if (point.size() != 2) point.fail("expected [diameter, mass fraction passing]");
      const double dk = point.at(0).as_number(Range::positive());
      const double pk = point.at(1).as_number(Range{0.0, 1.0, false, false});
      if (k > 0 && !(dk > sizes.passing.back().first)) point.at(0).fail("diameters must rise along the curve");
      if (k > 0 && pk < sizes.passing.back().second) point.at(1).fail("the mass fraction passing may not fall");
      if (k == 0 && pk != 0.0) point.at(1).fail("the curve starts at 0 passing (its smallest diameter)");
      if (k + 1 == curve->size() && pk != 1.0) point.at(1).fail("the curve ends at 1 passing (its largest diameter)");
      sizes.passing.emplace_back(dk, pk);
    }
    sizes.min_diameter = sizes.passing.front().first;
    sizes.max_diameter = sizes.passing.back().first;
    sizes.by = SizeDistribution::Weighting::mass;
  } else {
    d.allow_keys({"min", "max", "by"});
    sizes.min_diameter = d.number("min", Range::positive());
    sizes.max_diameter = d.number("max", Range::positive());
    if (sizes.max_diameter < sizes.min_diameter) d.child("max").fail("must be ≥ min");
    if (const auto by = d.find("by")) {
      const std::string w = by->as_string();
      if (w == "mass") sizes.by = SizeDistribution::Weighting::mass;
      else if (w != "number") by->fail("'" + w + "' is not a weighting; allowed: number, mass");
    }
  }
  return sizes;
}

bool scene_has_key(const std::string& path, const std::string& key) {
  std::string text;
  try {
    text = read_scene_file(path);
  } catch (const InputError&) {
    return false;  // the reader that follows says why
  }
  return scene_text_has_key(text, key);
}

bool scene_text_has_key(const std::string& text, const std::string& key) {
  try {
    const YAML::Node tree = YAML::Load(text);
    return tree.IsMap() && tree[key].IsDefined();
  } catch (const YAML::Exception&) {
    return false;  // the loader reports the syntax error with its line
  }
}

namespace {

Scene read_tree(YAML::Node tree, const std::string& file, const SceneSection* section) {
  Scene scene;
  scene.file = file;
  {
    YAML::Emitter out;
    out << tree;
    scene.text = std::string(out.c_str()) + "\n";
  }
  // Line numbers refer to the file as written: re-parse the emitted text only when overridden.
  const auto fname = std::make_shared<const std::string>(file);
  YamlNode root(tree, "", fname);
  if (section)
    root.allow_keys({"name", "domain", "gravity", "time_step", "skin", "materials", "laws", "interactions",
                     "particles", "walls", "output", "parallel", "guard", section->key.c_str()});
  else
    root.allow_keys({"name", "domain", "gravity", "time_step", "skin", "materials", "laws", "interactions",
                     "particles", "walls", "stages", "output", "parallel", "guard"});
  System& sys = scene.system;
  scene.name = root.string("name", "scene");
  if (root.has("name")) check_run_name(root.child("name"), scene.name);

  if (!section || root.has("domain")) {  // an apparatus section sets the domain of its box
    const YamlNode dom = root.child("domain");
    dom.allow_keys({"min", "max"});
    sys.domain_lo = dom.vec3("min");
    sys.domain_hi = dom.vec3("max");
    if (!(sys.domain_hi.x > sys.domain_lo.x && sys.domain_hi.y > sys.domain_lo.y && sys.domain_hi.z > sys.domain_lo.z))
      dom.fail("max must exceed min in x, y and z");
  }
  sys.gravity = root.vec3("gravity", {0.0, 0.0, -9.81});
  sys.dt = root.number("time_step", Range{0.0, 1.0, true, false});

  const YamlNode mats = root.child("materials");
  mats.expect_map();
  for (const auto& name : mats.keys()) sys.materials.push_back(read_material(mats.child(name), name));
  if (sys.materials.empty()) mats.fail("define at least one material");

  const std::size_t nm = sys.materials.size();
  std::vector<PairProperties> props;
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nm; ++b) props.push_back(material_pair(sys.materials[a], sys.materials[b]));
  if (auto inter = root.find("interactions")) read_interactions(*inter, sys, props);
  sys.pair_properties = PairTable<PairProperties>(nm, props);
  scene.base_interactions = sys.pair_properties;

  if (auto laws = root.find("laws")) {
    laws->allow_keys({"normal", "tangential", "cohesion"});
    auto pick = [&](const char* key, std::string& name, const std::vector<std::string>& known) {
      if (!laws->has(key)) return;
      const YamlNode n = laws->child(key);
      name = n.as_string();
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        std::string all;
        for (const auto& k : known) all += (all.empty() ? "" : ", ") + k;
        n.fail("unknown law '" + name + "' (known: " + all + ")");
      }
    };
    pick("normal", sys.law_names.normal, law_names<NormalModel>());
    pick("tangential", sys.law_names.tangential, law_names<TangentialModel>());
    pick("cohesion", sys.law_names.cohesion, law_names<CohesionModel>());
  }
  sys.rebind_laws(file + ": laws");

  if (section) section->read(root.child(section->key), scene);
  if (auto walls = root.find("walls")) {
    walls->expect_sequence();
    for (std::size_t k = 0; k < walls->size(); ++k) {
      sys.walls.push_back(read_wall(walls->at(k), sys));
      for (std::size_t q = 0; q + 1 < sys.walls.size(); ++q)
        if (sys.walls[q].name == sys.walls.back().name) walls->at(k).child("name").fail("duplicate wall name");
    }
  }
  if (!section || root.has("particles")) {
    read_particles(root.child("particles"), sys, directory_of(file));
    sys.particles.shrink_to_fit();
  }
  check_initial_placement(sys, file);

  double mean_d = 0.0;
  for (std::size_t i = 0; i < sys.particles.size(); ++i) mean_d += 2.0 * sys.particles.radius[i];
  mean_d /= static_cast<double>(sys.particles.size());
  scene.skin = root.number("skin", 0.1 * mean_d, Range::positive());

  const std::optional<YamlNode> stage_list = section ? std::nullopt : std::optional<YamlNode>(root.child("stages"));
  const std::size_t n_stages = stage_list ? stage_list->size() : 0;
  if (stage_list) {
    stage_list->expect_sequence();
    if (n_stages == 0) stage_list->fail("define at least one stage");
  }
  for (std::size_t k = 0; k < n_stages; ++k) {
    const YamlNode& stages = *stage_list;
    const YamlNode s = stages.at(k);
    s.allow_keys({"name", "duration", "stop_when", "interactions", "walls", "gravity"});
    Stage st;
    st.name = s.string("name", "stage" + std::to_string(k));
    st.stop.duration = s.number("duration", Range::positive());
    refuse_endless_phase(s.child("duration"), st.stop.duration / sys.dt, "duration / time_step");
    if (auto sw = s.find("stop_when")) {
      sw->allow_keys({"kinetic_energy_below", "max_speed_below", "check_every"});
      if (sw->has("kinetic_energy_below")) st.stop.kinetic_energy_below = sw->number("kinetic_energy_below", Range::positive());
      if (sw->has("max_speed_below")) st.stop.max_speed_below = sw->number("max_speed_below", Range::positive());
      st.stop.check_every = sw->integer("check_every", 1000, 1, std::int64_t{1} << 40);
    }
    if (auto inter = s.find("interactions")) {
      std::vector<PairProperties> p = scene.base_interactions.values();
      read_interactions(*inter, sys, p);
      st.interactions = PairTable<PairProperties>(nm, p);
    }
    if (auto w = s.find("walls")) {
      w->expect_map();
      for (const auto& name : w->keys()) {
        bool known = false;
        std::vector<std::string> names;
        for (const auto& wall : sys.walls) {
          names.push_back(wall.name);
          known = known || wall.name == name;
        }
        if (!known) w->child(name).fail("no wall of that name; did you mean '" + nearest(name, names) + "'?");
        st.wall_motions[name] = read_motion(w->child(name));
      }
    }
    if (s.has("gravity")) st.gravity = s.vec3("gravity");
    scene.stages.push_back(std::move(st));
  }

  if (auto par = root.find("parallel")) {
    par->allow_keys({"rebalance_threshold", "block_edge", "speed_balance_every", "speed_balance_threshold", "node_channels",
                     "thread_team"});
    // Repartitioning costs a migration of many grains: not for small gains (docs/scene-reference.md).
    scene.parallel.rebalance_threshold =
        par->number("rebalance_threshold", scene.parallel.rebalance_threshold, Range{1.0, std::numeric_limits<double>::infinity(), false, false});
    scene.parallel.block_edge = static_cast<int>(par->integer("block_edge", scene.parallel.block_edge, 0, 1'000'000));
    // Repartitioning by the ranks' measured speeds (sim/speed_balance.hpp).
    auto& sb = scene.parallel.speed_balance;
    sb.every = par->integer("speed_balance_every", sb.every, 0, 1'000'000'000);
    sb.threshold = par->number("speed_balance_threshold", sb.threshold, Range{1.0, std::numeric_limits<double>::infinity(), false, false});
    // The ghost update through shared memory between ranks of a node (parallel/node_channels.hpp).
    scene.parallel.node_channels = par->boolean("node_channels", scene.parallel.node_channels);
    // The plain steps' threads kept in one parallel region (core/thread_team.hpp).
    scene.parallel.thread_team = par->boolean("thread_team", scene.parallel.thread_team);
  }
  if (auto g = root.find("guard")) {
    g->allow_keys({"max_travel", "overlap_warning"});
    sys.guard.max_travel = g->number("max_travel", sys.guard.max_travel, Range{0.0, 1.0, true, false});
    sys.guard.overlap_warning = g->number("overlap_warning", sys.guard.overlap_warning, Range{0.0, 1.0, true, false});
  }
  if (auto out = root.find("output")) {
    out->allow_keys({"series_every", "snapshot_every", "energy_accounts"});
    sys.energy_accounts = out->boolean("energy_accounts", sys.energy_accounts);
    scene.output.series_every = out->integer("series_every", scene.output.series_every, 1, std::int64_t{1} << 40);
    scene.output.snapshot_every = out->integer("snapshot_every", scene.output.snapshot_every, 0, std::int64_t{1} << 40);
  }
  return scene;
}

Scene read_scene(const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
                 const SceneSection* section) {
  YAML::Node tree = parse_yaml(text, file);
  std::string added;  // the keys --set added to the file's, named in any error of the scene
  for (const auto& o : overrides)
    if (apply_override(tree, o, file)) added += (added.empty() ? "" : ", ") + o.substr(0, o.find('='));
  try {
    return read_tree(tree, file, section);
  } catch (const InputError& e) {
    if (added.empty()) throw;
    throw InputError(std::string(e.what()) + " [--set added " + added + ", absent from " + file + "]");
  }
}

}  // namespace

Scene load_scene_text(const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
                      const SceneSection* section) {
  try {
    return read_scene(text, file, overrides, section);
  } catch (const YAML::Exception& e) {
    // A shape the reader did not expect (found by fuzzing, tests/fuzz/regressions): still the
    // user's input, with its line.
    throw InputError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

}  // namespace sable
