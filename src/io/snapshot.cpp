#include "sable/io/snapshot.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include "sable/core/error.hpp"
#include "sable/io/output_dir.hpp"
#include "sable/io/parallel_h5.hpp"
#include "sable/sim/contact_probe.hpp"

namespace sable {

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is written as three doubles");

void push(std::vector<double>& v, const Vec3& x) {
  v.push_back(x.x);
  v.push_back(x.y);
  v.push_back(x.z);
}

// One field's owned rows; Vec3 as three columns.
template <class T>
void write_field(hid_t g, const std::string& name, const std::vector<T>& field, std::size_t n, const Comm& comm) {
  if constexpr (std::is_same_v<T, Vec3>)
    h5::write_rows<double>(g, name, reinterpret_cast<const double*>(field.data()), n, 3, comm);
  else
    h5::write_rows<T>(g, name, field.data(), n, 1, comm);
}

// A table written one column at a time: visit(f) calls f(row) for every row in a fixed order, and
// each column is gathered by a pass of its own and written in pieces of kPieceRows rows. Only one
// piece is held on top of the run's memory (the whole table at once doubled the peak memory of a
// snapshot of 1e5 grains, docs/performance.md).
template <class Visit>
class ColumnWriter {
 public:
  ColumnWriter(hid_t group, Visit visit, const Comm& comm) : g_(group), visit_(std::move(visit)), comm_(comm) {
    visit_([&](const auto&) { ++rows_; });
  }
  static constexpr std::size_t kPieceRows = std::size_t{1} << 15;

  // get(row, out) appends `width` values of type T.
  template <class T, class Get>
  void column(const char* name, std::size_t width, Get get) {
    h5::RowAppender<T> out(g_, name, rows_, width, comm_);
    std::vector<T> buf;
    buf.reserve(std::min(rows_, kPieceRows) * width);
    visit_([&](const auto& row) {
      get(row, buf);
      if (buf.size() >= kPieceRows * width) {
        out.append(buf.data(), buf.size() / width);
        buf.clear();
      }
    });
    out.append(buf.data(), buf.size() / width);
  }

 private:
  hid_t g_;
  Visit visit_;
  const Comm& comm_;
  std::size_t rows_ = 0;
};

// Grain–grain or grain–wall contacts of this rank (each counted once over the ranks).
void write_contacts(hid_t file, const System& sys, const NeighborSearch& nb, bool walls) {
  const auto& p = sys.particles;
  const int width = walls ? nb.walls().width : nb.pairs().width;
  h5::Handle g = h5::create_group(file, walls ? "wall_contacts" : "contacts");
  auto visit = [&](auto&& f) {
    for_each_contact(sys, nb, [&](const ContactView& c) {
      if (c.is_wall == walls) f(c);
    });
  };
  ColumnWriter table(g.get(), visit, sys.comm);
  table.column<std::int64_t>(walls ? "particle" : "i", 1, [&](const ContactView& c, auto& out) { out.push_back(p.id[c.i]); });
  table.column<std::int64_t>(walls ? "wall" : "j", 1, [&](const ContactView& c, auto& out) {
    out.push_back(walls ? static_cast<std::int64_t>(c.j) : p.id[c.j]);
  });
  table.column<double>("normal", 3, [](const ContactView& c, auto& out) { push(out, c.outcome->g.normal); });
  table.column<double>("normal_force", 1, [](const ContactView& c, auto& out) { out.push_back(c.outcome->normal.total()); });
  table.column<double>("tangential_force", 3, [](const ContactView& c, auto& out) { push(out, c.outcome->tangential); });
  table.column<double>("cohesion_force", 1, [](const ContactView& c, auto& out) { out.push_back(c.outcome->cohesion); });
  table.column<double>("overlap", 1, [](const ContactView& c, auto& out) { out.push_back(c.outcome->g.overlap()); });
  if (width > 0)
    table.column<double>("history", static_cast<std::size_t>(width), [](const ContactView& c, auto& out) {
      out.insert(out.end(), c.history, c.history + c.history_width);
    });
  h5::write_attribute(g.get(), "history_width", static_cast<long long>(width));
}

// The active history entries this rank counts (each pair once over the ranks), by global ids.
void write_history(hid_t file, const System& sys, const NeighborSearch& nb) {
  const auto& p = sys.particles;
  h5::Handle g = h5::create_group(file, "history");
  struct Entry {
    std::int64_t a, b;
    const double* state;
  };
  auto one = [&](const PairList& list, bool walls) {
    auto visit = [&](auto&& f) {
      if (walls) {
        for (std::uint32_t i = 0; i + 1 < list.row_start.size() && list.width > 0; ++i)
          for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k)
            if (p.is_owned(i) && is_active(list.state(k), list.width)) f(Entry{p.id[i], list.partner[k], list.state(k)});
        return;
      }
      // Each pair once over all ranks: by the owner of its grain of smaller id.
      for_each_active_pair(sys, list, [&](std::uint32_t i, std::uint32_t j, std::int64_t a, std::int64_t b, const double* state) {
        if (p.counts_pair(i, j)) f(Entry{a, b, state});
      });
    };
    h5::Handle sub = h5::create_group(g.get(), walls ? "walls" : "pairs");
    ColumnWriter table(sub.get(), visit, sys.comm);
    table.column<std::int64_t>(walls ? "particle" : "a", 1, [](const Entry& e, auto& out) { out.push_back(e.a); });
    table.column<std::int64_t>(walls ? "wall" : "b", 1, [](const Entry& e, auto& out) { out.push_back(e.b); });
    const auto w = static_cast<std::size_t>(std::max(1, list.width));
    table.column<double>("state", w, [&](const Entry& e, auto& out) {
      if (list.width == 0) out.push_back(0.0);
      else out.insert(out.end(), e.state, e.state + list.width);
    });
    h5::write_attribute(sub.get(), "width", static_cast<long long>(list.width));
  };
  one(nb.pairs(), false);
  one(nb.walls(), true);
}

}  // namespace

std::string snapshot_path(const std::string& run_dir, std::int64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "/snapshots/step_%010lld.h5", static_cast<long long>(step));
  return run_dir + buf;
}

double RunPosition::value(const std::string& name, const std::string& file) const {
  for (const auto& [n, v] : carried)
    if (n == name) return v;
  throw InputError(file + ": the snapshot carries no '" + name + "' (not a snapshot of this kind of run)");
}

std::string diagnostic_path(const std::string& run_dir, std::int64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "/diagnostic_step_%010lld.h5", static_cast<long long>(step));
  return run_dir + buf;
}

void write_snapshot(const std::string& path, const System& sys, const NeighborSearch& nb, const std::string& scene_text,
                    const RunPosition& at, const std::string& diagnosis) {
  const Comm& comm = sys.comm;
  const std::string tmp = path + ".tmp";
  {
    h5::Handle file = h5::create_parallel_file(tmp, comm);
    const hid_t f = file.get();
    const auto& p = sys.particles;
    const std::size_t n = p.owned();
    h5::write_attribute(f, "format", std::string(kSnapshotFormat));
    h5::write_attribute(f, "version", std::string(SABLE_VERSION));
    h5::write_attribute(f, "step", static_cast<long long>(sys.step));
    h5::write_attribute(f, "time", sys.time);
    h5::write_attribute(f, "dt", sys.dt);
    // A dataset, not an attribute: attributes are limited to 64 KB, and a scene listing its grains
    // is larger (rank 0 writes the bytes, the others nothing).
    h5::write_rows<char>(f, "scene", scene_text.data(), comm.root() ? scene_text.size() : 0, 1, comm);
    h5::write_attribute(f, "laws", sys.law_names.normal + "/" + sys.law_names.tangential + "/" + sys.law_names.cohesion);
    h5::write_attribute(f, "stage", static_cast<long long>(at.stage));
    h5::write_attribute(f, "stage_step", static_cast<long long>(at.stage_step));
    h5::write_attribute(f, "stage_start", at.stage_start);
    std::string carried;
    for (const auto& [name, value] : at.carried) {
      carried += (carried.empty() ? "" : ",") + name;
      h5::write_attribute(f, "carried." + name, value);
    }
    h5::write_attribute(f, "carried", carried);
    h5::write_attribute(f, "grains", static_cast<long long>(comm.sum(static_cast<std::int64_t>(n))));
    h5::write_attribute(f, "ranks", static_cast<long long>(comm.size()));
    if (!diagnosis.empty()) h5::write_attribute(f, "diagnosis", diagnosis);
    {
      h5::Handle g = h5::create_group(f, "particles");
      p.for_each_field([&](const FieldInfo& info, const auto& field) {
        if (info.saved) write_field(g.get(), std::string(info.name), field, n, comm);
      });
    }
    write_contacts(f, sys, nb, false);
    write_contacts(f, sys, nb, true);
    write_history(f, sys, nb);
    {
      // Walls are the same on every rank: rank 0 writes them.
      h5::Handle g = h5::create_group(f, "walls");
      std::vector<double> disp, vel, force, torque, work, shift;
      std::string names;
      for (const auto& w : sys.walls) {
        push(disp, w.displacement);
        push(vel, w.velocity);
        push(force, w.force);
        push(torque, w.torque);
        push(shift, w.shift_at_build);
        work.push_back(w.work);
        names += (names.empty() ? "" : ",") + w.name;
      }
      const std::size_t rows = comm.root() ? sys.walls.size() : 0;
      h5::write_rows(g.get(), "displacement", disp.data(), rows, 3, comm);
      h5::write_rows(g.get(), "velocity", vel.data(), rows, 3, comm);
      h5::write_rows(g.get(), "force", force.data(), rows, 3, comm);
      h5::write_rows(g.get(), "torque", torque.data(), rows, 3, comm);
      h5::write_rows(g.get(), "shift_at_build", shift.data(), rows, 3, comm);
      h5::write_rows(g.get(), "work", work.data(), rows, 1, comm);
      h5::write_attribute(g.get(), "names", names);
    }
  }
  // The file is complete on disk once every rank has closed it.
  comm.barrier();
  if (comm.root()) std::filesystem::rename(tmp, path);
  comm.barrier();
}

void write_xdmf(const std::string& run_dir, const std::vector<std::string>& snapshots, const std::vector<double>& times,
                const std::vector<std::int64_t>& grains) {
  std::string x = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
                  "  <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  char buf[512];
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const long long n = grains[k];
    const std::string& f = snapshots[k];
    std::snprintf(buf, sizeof buf, "   <Grid Name=\"step\" GridType=\"Uniform\">\n    <Time Value=\"%.17g\"/>\n"
                  "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%lld\"/>\n", times[k], n);
    x += buf;
    std::snprintf(buf, sizeof buf, "    <Geometry GeometryType=\"XYZ\">\n     <DataItem Dimensions=\"%lld 3\" "
                  "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/particles/position</DataItem>\n    </Geometry>\n", n, f.c_str());
    x += buf;
    const char* fields[][3] = {{"radius", "Scalar", ""}, {"velocity", "Vector", " 3"}, {"angular_velocity", "Vector", " 3"},
                               {"force", "Vector", " 3"}};
    for (const auto& a : fields) {
      std::snprintf(buf, sizeof buf, "    <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n     <DataItem "
                    "Dimensions=\"%lld%s\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/particles/%s</DataItem>\n"
                    "    </Attribute>\n", a[0], a[1], n, a[2], f.c_str(), a[0]);
      x += buf;
    }
    std::snprintf(buf, sizeof buf, "    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n     <DataItem "
                  "Dimensions=\"%lld\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">%s:/particles/id</DataItem>\n"
                  "    </Attribute>\n   </Grid>\n", n, f.c_str());
    x += buf;
  }
  x += "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_file_atomically(run_dir + "/snapshots.xdmf", x);
}

}  // namespace sable
