#include "sable/shear/sample_file.hpp"

#include <algorithm>
#include <filesystem>

#include "sable/core/error.hpp"
#include "sable/io/hdf5_handle.hpp"
#include "sable/parallel/particle_packing.hpp"

namespace sable {

namespace {

constexpr const char* kFormat = "sable-sample-1";

std::vector<double> flat(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& x : v) {
    out.push_back(x.x);
    out.push_back(x.y);
    out.push_back(x.z);
  }
  return out;
}

std::vector<Vec3> vecs(const std::vector<double>& d, std::size_t n, const std::string& what) {
  if (d.size() != 3 * n) throw RunError(what + " has " + std::to_string(d.size()) + " values, expected " + std::to_string(3 * n));
  std::vector<Vec3> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = {d[3 * i], d[3 * i + 1], d[3 * i + 2]};
  return out;
}

template <class T>
std::vector<long long> as_ll(const std::vector<T>& v) {
  return {v.begin(), v.end()};
}

}  // namespace

SampleState capture_sample(const System& sys) {
  // Every rank sends its grains to every rank (a prepared sample is a few thousand grains), and
  // all hold the whole sample, ordered by id: the same on any number of ranks.
  const auto& p = sys.particles;
  std::vector<std::byte> mine;
  ByteWriter w(mine);
  for (std::size_t i = 0; i < p.owned(); ++i) {
    w.put(p.id[i]);
    w.put(p.material[i]);
    w.put(p.contact_count[i]);
    w.put(p.radius[i]);
    w.put(p.position[i]);
    w.put(p.velocity[i]);
    w.put(p.angular_velocity[i]);
  }
  const std::vector<std::vector<std::byte>> send(static_cast<std::size_t>(sys.comm.size()), mine);
  const auto all = sys.comm.exchange(send);
  struct Grain {
    std::int64_t id;
    std::int32_t material, contacts;
    double radius;
    Vec3 x, v, w;
  };
  std::vector<Grain> grains;
  for (const auto& buf : all) {
    ByteReader in(buf);
    while (!in.done()) {
      Grain g;
      g.id = in.get<std::int64_t>();
      g.material = in.get<std::int32_t>();
      g.contacts = in.get<std::int32_t>();
      g.radius = in.get<double>();
      g.x = in.get<Vec3>();
      g.v = in.get<Vec3>();
      g.w = in.get<Vec3>();
      grains.push_back(g);
    }
  }
  std::sort(grains.begin(), grains.end(), [](const Grain& a, const Grain& b) { return a.id < b.id; });
  SampleState s;
  for (const auto& g : grains) {
    s.id.push_back(g.id);
    s.material.push_back(g.material);
    s.contact_count.push_back(g.contacts);
    s.radius.push_back(g.radius);
    s.position.push_back(g.x);
    s.velocity.push_back(g.v);
    s.angular_velocity.push_back(g.w);
  }
  for (const auto& wall : sys.walls) {
    s.wall_displacement.push_back(wall.displacement);
    s.wall_velocity.push_back(wall.velocity);
  }
  return s;
}

void restore_sample(const SampleState& s, System& sys, const std::string& file) {
  if (s.wall_displacement.size() != sys.walls.size())
    throw InputError(file + ": the sample has " + std::to_string(s.wall_displacement.size()) +
                     " walls, the scene " + std::to_string(sys.walls.size()));
  ParticleStore p;
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    const auto m = s.material[i];
    if (m < 0 || static_cast<std::size_t>(m) >= sys.materials.size())
      throw InputError(file + ": grain " + std::to_string(s.id[i]) + " has material " + std::to_string(m) +
                       ", the scene has " + std::to_string(sys.materials.size()));
    p.add(s.id[i], m, s.radius[i], sys.materials[static_cast<std::size_t>(m)].density, s.position[i], s.velocity[i],
          s.angular_velocity[i]);
    p.contact_count[i] = s.contact_count[i];
  }
  p.set_owned(s.id.size());
  sys.particles = std::move(p);
  for (std::size_t w = 0; w < sys.walls.size(); ++w) {
    sys.walls[w].displacement = s.wall_displacement[w];
    sys.walls[w].velocity = s.wall_velocity[w];
    sys.walls[w].work = 0.0;
  }
  sys.time = 0.0;
  sys.step = 0;
}

void write_sample(const std::string& path, const SampleState& s) {
  const std::string tmp = path + ".tmp";
  {
    h5::Handle file = h5::create_file(tmp);
    const hid_t f = file.get();
    h5::write_attribute(f, "format", std::string(kFormat));
    h5::write_attribute(f, "version", std::string(SABLE_VERSION));
    h5::write_attribute(f, "key", s.key);
    h5::write_attribute(f, "preparation_friction", s.preparation_friction);
    h5::write_attribute(f, "solid_fraction", s.solid_fraction);
    h5::write_doubles(f, "trial_friction", s.trial_friction, 1);
    h5::write_doubles(f, "trial_solid_fraction", s.trial_solid_fraction, 1);
    h5::write_int64(f, "id", as_ll(s.id), 1);
    h5::write_int64(f, "material", as_ll(s.material), 1);
    h5::write_int64(f, "contact_count", as_ll(s.contact_count), 1);
    h5::write_doubles(f, "radius", s.radius, 1);
    h5::write_doubles(f, "position", flat(s.position), 3);
    h5::write_doubles(f, "velocity", flat(s.velocity), 3);
    h5::write_doubles(f, "angular_velocity", flat(s.angular_velocity), 3);
    h5::write_doubles(f, "wall_displacement", flat(s.wall_displacement), 3);
    h5::write_doubles(f, "wall_velocity", flat(s.wall_velocity), 3);
  }
  std::filesystem::rename(tmp, path);
}

SampleState read_sample(const std::string& path, const std::string& expected_key) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such sample file");
  SampleState s;
  try {
    h5::Handle file = h5::open_file_readonly(path);
    const hid_t f = file.get();
    if (!h5::has_attribute(f, "format")) throw InputError(path + ": not a sable sample (no 'format' attribute)");
    const std::string format = h5::read_attribute_string(f, "format");
    if (format != kFormat)
      throw InputError(path + ": sample format '" + format + "', this sable reads '" + kFormat + "'");
    s.key = h5::read_attribute_string(f, "key");
    if (s.key != expected_key)
      throw InputError(path + ": prepared for another scene (key " + s.key + ", this scene's is " + expected_key + ")");
    s.preparation_friction = h5::read_attribute_double(f, "preparation_friction");
    s.solid_fraction = h5::read_attribute_double(f, "solid_fraction");
    s.trial_friction = h5::read_doubles(f, "trial_friction");
    s.trial_solid_fraction = h5::read_doubles(f, "trial_solid_fraction");
    const auto id = h5::read_int64(f, "id");
    const std::size_t n = id.size();
    s.id.assign(id.begin(), id.end());
    const auto mat = h5::read_int64(f, "material");
    const auto cc = h5::read_int64(f, "contact_count");
    s.radius = h5::read_doubles(f, "radius");
    if (mat.size() != n || cc.size() != n || s.radius.size() != n)
      throw RunError("per-grain datasets differ in length");
    s.material.assign(mat.begin(), mat.end());
    s.contact_count.assign(cc.begin(), cc.end());
    s.position = vecs(h5::read_doubles(f, "position"), n, "position");
    s.velocity = vecs(h5::read_doubles(f, "velocity"), n, "velocity");
    s.angular_velocity = vecs(h5::read_doubles(f, "angular_velocity"), n, "angular_velocity");
    const auto wd = h5::read_doubles(f, "wall_displacement");
    s.wall_displacement = vecs(wd, wd.size() / 3, "wall_displacement");
    s.wall_velocity = vecs(h5::read_doubles(f, "wall_velocity"), wd.size() / 3, "wall_velocity");
  } catch (const RunError& e) {
    throw InputError(path + ": unreadable sample (" + e.what() + "); delete it to prepare the sample again");
  }
  return s;
}

}  // namespace sable
