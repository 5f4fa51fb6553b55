#include "sable/io/snapshot.hpp"

#include <cstdio>
#include <filesystem>

#include "sable/io/hdf5_handle.hpp"
#include "sable/sim/contact_probe.hpp"

namespace sable {

namespace {

void push(std::vector<double>& v, const Vec3& x) {
  v.push_back(x.x);
  v.push_back(x.y);
  v.push_back(x.z);
}

struct ContactColumns {
  std::vector<long long> a, b;
  std::vector<double> normal, fn, ft, fcoh, overlap, history;
  void add(long long ia, long long ib, const ContactView& v) {
    const PairOutcome& o = *v.outcome;
    a.push_back(ia);
    b.push_back(ib);
    push(normal, o.g.normal);
    fn.push_back(o.normal.total());
    push(ft, o.tangential);
    fcoh.push_back(o.cohesion);
    overlap.push_back(o.g.overlap());
    history.insert(history.end(), v.history, v.history + v.history_width);
  }
  void write(hid_t file, const std::string& group, const char* a_name, const char* b_name, int width) {
    h5::Handle g = h5::create_group(file, group);
    h5::write_int64(g.get(), a_name, a, 1);
    h5::write_int64(g.get(), b_name, b, 1);
    h5::write_doubles(g.get(), "normal", normal, 3);
    h5::write_doubles(g.get(), "normal_force", fn, 1);
    h5::write_doubles(g.get(), "tangential_force", ft, 3);
    h5::write_doubles(g.get(), "cohesion_force", fcoh, 1);
    h5::write_doubles(g.get(), "overlap", overlap, 1);
    if (width > 0) h5::write_doubles(g.get(), "history", history, static_cast<std::size_t>(width));
    h5::write_attribute(g.get(), "history_width", static_cast<long long>(width));
  }
};

}  // namespace

std::string snapshot_path(const std::string& run_dir, std::int64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "/snapshots/step_%010lld.h5", static_cast<long long>(step));
  return run_dir + buf;
}

void write_snapshot(const std::string& path, const System& sys, const NeighborSearch& nb, const std::string& scene_text) {
  const std::string tmp = path + ".tmp";
  {
    h5::Handle file = h5::create_file(tmp);
    const hid_t f = file.get();
    h5::write_attribute(f, "step", static_cast<long long>(sys.step));
    h5::write_attribute(f, "time", sys.time);
    h5::write_attribute(f, "dt", sys.dt);
    h5::write_attribute(f, "version", std::string(SABLE_VERSION));
    h5::write_attribute(f, "format", std::string("sable-snapshot-1"));
    h5::write_attribute(f, "scene", scene_text);
    h5::write_attribute(f, "laws", sys.law_names.normal + "/" + sys.law_names.tangential + "/" + sys.law_names.cohesion);

    const auto& p = sys.particles;
    const std::size_t n = p.owned();
    {
      h5::Handle g = h5::create_group(f, "particles");
      std::vector<long long> id(n), mat(n);
      std::vector<double> r(n), water(n), x, v, w, force, torque;
      for (std::size_t i = 0; i < n; ++i) {
        id[i] = p.id[i];
        mat[i] = p.material[i];
        r[i] = p.radius[i];
        water[i] = p.water[i];
        push(x, p.position[i]);
        push(v, p.velocity[i]);
        push(w, p.angular_velocity[i]);
        push(force, p.force[i]);
        push(torque, p.torque[i]);
      }
      h5::write_int64(g.get(), "id", id, 1);
      h5::write_int64(g.get(), "material", mat, 1);
      h5::write_doubles(g.get(), "radius", r, 1);
      h5::write_doubles(g.get(), "position", x, 3);
      h5::write_doubles(g.get(), "velocity", v, 3);
      h5::write_doubles(g.get(), "angular_velocity", w, 3);
      h5::write_doubles(g.get(), "force", force, 3);
      h5::write_doubles(g.get(), "torque", torque, 3);
      h5::write_doubles(g.get(), "water", water, 1);
    }
    ContactColumns pairs, walls;
    for_each_contact(sys, nb, [&](const ContactView& c) {
      if (c.is_wall)
        walls.add(p.id[c.i], c.j, c);
      else
        pairs.add(p.id[c.i], p.id[c.j], c);
    });
    pairs.write(f, "contacts", "i", "j", nb.pairs().width);
    walls.write(f, "wall_contacts", "particle", "wall", nb.walls().width);
    {
      h5::Handle g = h5::create_group(f, "walls");
      std::vector<double> disp, vel, force, torque, work;
      std::string names;
      for (const auto& w : sys.walls) {
        push(disp, w.displacement);
        push(vel, w.velocity);
        push(force, w.force);
        push(torque, w.torque);
        work.push_back(w.work);
        names += (names.empty() ? "" : ",") + w.name;
      }
      h5::write_doubles(g.get(), "displacement", disp, 3);
      h5::write_doubles(g.get(), "velocity", vel, 3);
      h5::write_doubles(g.get(), "force", force, 3);
      h5::write_doubles(g.get(), "torque", torque, 3);
      h5::write_doubles(g.get(), "work", work, 1);
      h5::write_attribute(g.get(), "names", names);
    }
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace sable
