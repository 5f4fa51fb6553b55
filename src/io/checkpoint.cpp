#include "sable/io/checkpoint.hpp"

#include <filesystem>
#include <sstream>
#include <type_traits>

#include "sable/core/error.hpp"
#include "sable/io/parallel_h5.hpp"

namespace sable {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, sep);) out.push_back(part);
  return out;
}

template <class T>
void read_field(hid_t g, const std::string& file, const std::string& name, std::vector<T>& field, std::size_t first,
                std::size_t count) {
  if (!h5::has_link(g, name)) throw InputError(file + ": the snapshot has no dataset particles/" + name);
  if constexpr (std::is_same_v<T, Vec3>) {
    const auto v = h5::read_rows<double>(g, name, first, count);
    if (v.size() != 3 * count) throw InputError(file + ": particles/" + name + " is not a table of 3 columns");
    for (std::size_t k = 0; k < count; ++k) field[k] = {v[3 * k], v[3 * k + 1], v[3 * k + 2]};
  } else {
    const auto v = h5::read_rows<T>(g, name, first, count);
    for (std::size_t k = 0; k < count; ++k) field[k] = v[k];
  }
}

std::vector<Vec3> read_vectors(hid_t g, const std::string& name, std::size_t n) {
  const auto v = h5::read_rows<double>(g, name, 0, n);
  std::vector<Vec3> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = {v[3 * k], v[3 * k + 1], v[3 * k + 2]};
  return out;
}

HistoryArchive read_history(hid_t g, const std::string& name, const char* a_name, const char* b_name) {
  h5::Handle sub = h5::open_group(g, name);
  const int width = static_cast<int>(h5::read_attribute_int64(sub.get(), "width"));
  HistoryArchive h(width);
  const std::size_t n = h5::shape(sub.get(), a_name).first;
  const auto a = h5::read_rows<std::int64_t>(sub.get(), a_name, 0, n);
  const auto b = h5::read_rows<std::int64_t>(sub.get(), b_name, 0, n);
  const auto s = h5::read_rows<double>(sub.get(), "state", 0, n);
  const auto w = static_cast<std::size_t>(std::max(1, width));
  for (std::size_t k = 0; k < n; ++k) h.add({a[k], b[k]}, s.data() + k * w);
  h.sort();
  return h;
}

}  // namespace

Checkpoint read_checkpoint(const std::string& path, const Comm& comm, const std::string& command) {
  Checkpoint cp;
  cp.path = path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(command + " " + path + ": no such file (give a snapshot, results/<run>/snapshots/step_*.h5)");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw InputError(command + " " + path + ": not a readable HDF5 file (truncated or not a snapshot)");
  try {
    h5::Handle file = h5::open_parallel_file(path, comm);
    const hid_t f = file.get();
    if (!h5::has_attribute(f, "format"))
      throw InputError(command + " " + path + ": not a sable snapshot (no 'format' attribute)");
    const std::string format = h5::read_attribute_string(f, "format");
    if (format != kSnapshotFormat)
      throw InputError(command + " " + path + ": snapshot format '" + format + "'; this sable restarts from '" +
                       kSnapshotFormat + "' only");
    const std::string version = h5::read_attribute_string(f, "version");
    if (version != SABLE_VERSION)
      throw InputError(command + " " + path + ": written by sable " + version + ", this is sable " + SABLE_VERSION +
                       "; a bit-identical continuation needs the same version");
    if (h5::has_attribute(f, "diagnosis")) cp.diagnosis = h5::read_attribute_string(f, "diagnosis");
    if (h5::has_link(f, "scene")) {
      const auto n = h5::shape(f, "scene").first;
      const std::vector<char> text = h5::read_rows<char>(f, "scene", 0, n);
      cp.scene_text.assign(text.begin(), text.end());
    } else {
      cp.scene_text = h5::read_attribute_string(f, "scene");  // snapshots of sable 0.1.0 before the dataset
    }
    cp.laws = h5::read_attribute_string(f, "laws");
    cp.step = h5::read_attribute_int64(f, "step");
    cp.time = h5::read_attribute_double(f, "time");
    cp.dt = h5::read_attribute_double(f, "dt");
    cp.at.stage = h5::read_attribute_int64(f, "stage");
    cp.at.stage_step = h5::read_attribute_int64(f, "stage_step");
    cp.at.stage_start = h5::read_attribute_double(f, "stage_start");
    if (h5::has_attribute(f, "carried"))
      for (const auto& name : split(h5::read_attribute_string(f, "carried"), ','))
        cp.at.carried.emplace_back(name, h5::read_attribute_double(f, "carried." + name));
    cp.grains = h5::read_attribute_int64(f, "grains");

    h5::Handle g = h5::open_group(f, "particles");
    if (!h5::has_link(g.get(), "id") || h5::shape(g.get(), "id").first != static_cast<std::size_t>(cp.grains))
      throw InputError(command + " " + path + ": particles/id does not hold the " + std::to_string(cp.grains) +
                       " grains the snapshot announces (truncated?)");
    const auto n = static_cast<std::size_t>(cp.grains);
    const auto r = static_cast<std::size_t>(comm.rank()), p = static_cast<std::size_t>(comm.size());
    const std::size_t first = n * r / p, count = n * (r + 1) / p - first;
    cp.particles.resize(count);
    cp.particles.set_owned(count);
    cp.particles.for_each_field([&](const FieldInfo& info, auto& field) {
      if (info.saved) read_field(g.get(), path, std::string(info.name), field, first, count);
    });

    h5::Handle w = h5::open_group(f, "walls");
    const auto names = split(h5::read_attribute_string(w.get(), "names"), ',');
    const std::size_t nw = names.size();
    const auto disp = read_vectors(w.get(), "displacement", nw), vel = read_vectors(w.get(), "velocity", nw);
    const auto force = read_vectors(w.get(), "force", nw), torque = read_vectors(w.get(), "torque", nw);
    const auto shift = read_vectors(w.get(), "shift_at_build", nw);
    const auto work = h5::read_rows<double>(w.get(), "work", 0, nw);
    for (std::size_t k = 0; k < nw; ++k) cp.walls.push_back({names[k], disp[k], vel[k], force[k], torque[k], shift[k], work[k]});

    h5::Handle h = h5::open_group(f, "history");
    cp.history.pairs = read_history(h.get(), "pairs", "a", "b");
    cp.history.walls = read_history(h.get(), "walls", "particle", "wall");
  } catch (const RunError& e) {
    throw InputError(command + " " + path + ": cannot read the snapshot (" + e.what() + ")");
  }
  return cp;
}

void refuse_diagnostic(const Checkpoint& cp) {
  if (!cp.diagnosis.empty())
    throw InputError("--restart " + cp.path + ": a diagnostic snapshot of a failed step (" + cp.diagnosis +
                     "); restart from a snapshot in snapshots/");
}

void restore_checkpoint(Checkpoint& cp, System& sys) {
  const std::string laws = sys.law_names.normal + "/" + sys.law_names.tangential + "/" + sys.law_names.cohesion;
  if (laws != cp.laws)
    throw InputError("--restart " + cp.path + ": the snapshot ran the laws " + cp.laws + ", the scene has " + laws);
  if (cp.walls.size() != sys.walls.size())
    throw InputError("--restart " + cp.path + ": the snapshot has " + std::to_string(cp.walls.size()) +
                     " walls, the scene " + std::to_string(sys.walls.size()));
  for (std::size_t k = 0; k < cp.walls.size(); ++k) {
    const WallState& s = cp.walls[k];
    Wall& w = sys.walls[k];
    if (s.name != w.name)
      throw InputError("--restart " + cp.path + ": wall " + std::to_string(k) + " is '" + s.name +
                       "' in the snapshot, '" + w.name + "' in the scene");
    w.displacement = s.displacement;
    w.velocity = s.velocity;
    w.force = s.force;
    w.torque = s.torque;
    w.shift_at_build = s.shift_at_build;
    w.work = s.work;
  }
  sys.particles = std::move(cp.particles);
  sys.step = cp.step;
  sys.time = cp.time;
  sys.dt = cp.dt;
}

}  // namespace sable
