#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sable/io/checkpoint.hpp"
#include "sable/io/hdf5_handle.hpp"
#include "sable/io/output_dir.hpp"
#include "sable/io/snapshot.hpp"
#include "sable/scene/scene.hpp"
#include "sable/sim/contact_probe.hpp"
#include "sable/sim/simulation.hpp"
#include "support/test_system.hpp"

namespace sable {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sable_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(OutputDir, AnExplicitFolderHoldingResultsIsNeverOverwritten) {
  const fs::path d = fresh_dir("explicit");
  fs::create_directories(d);
  std::ofstream(d / "series.csv") << "precious";
  EXPECT_THROW(prepare_output_dir(d.string(), "x"), InputError);
  std::ifstream in(d / "series.csv");
  std::string s;
  in >> s;
  EXPECT_EQ(s, "precious");
  fs::remove_all(d);
}

TEST(OutputDir, DefaultFoldersAreNumberedInsteadOfReused) {
  const fs::path d = fresh_dir("default");
  fs::create_directories(d);
  const auto cwd = fs::current_path();
  fs::current_path(d);
  const auto a = prepare_output_dir("", "run");
  const auto b = prepare_output_dir("", "run");
  fs::current_path(cwd);
  EXPECT_NE(a, b);
  EXPECT_EQ(b, "results/run-2");
  fs::remove_all(d);
}

TEST(OutputDir, AnUnwritableFolderIsReported) {
  if (::geteuid() == 0) {
    EXPECT_THROW(prepare_output_dir("/proc/sable-cannot-write-here", "x"), InputError);
  } else {
    EXPECT_THROW(prepare_output_dir("/sable-cannot-write-here", "x"), InputError);
  }
}

TEST(Snapshot, WritesParticlesContactsAndWallsThatReadBack) {
  const char* text = R"(name: snap
domain: {min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.03]}
time_step: 1.0e-6
materials: {glass: {density: 2546, young: 62.0e9, poisson: 0.25}}
laws: {normal: linear, tangential: spring}
particles:
  - grains: [{position: [0, 0, 0.001499], radius: 1.5e-3, material: glass}, {position: [0, 0, 0.004498], radius: 1.5e-3, material: glass}]
walls: [{name: floor, material: glass, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}]
stages: [{duration: 0.001}]
)";
  Scene scene = load_scene_text(text, "snap.yaml");
  Simulation sim(scene.system, scene.skin);
  sim.setup();
  sim.step();
  const fs::path d = fresh_dir("snap");
  fs::create_directories(d);
  const std::string path = (d / "s.h5").string();
  write_snapshot(path, sim.system(), sim.neighbors(), scene.text);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  h5::Handle f = h5::open_file_readonly(path);
  h5::Handle g(H5Gopen2(f.get(), "particles", H5P_DEFAULT), H5Gclose, "open particles");
  const auto x = h5::read_doubles(g.get(), "position");
  ASSERT_EQ(x.size(), 6u);
  const auto ids = h5::read_int64(g.get(), "id");
  const std::size_t k = ids[0] == 0 ? 0 : 1;
  EXPECT_EQ(x[3 * k + 2], sim.system().particles.position[0].z);
  h5::Handle c(H5Gopen2(f.get(), "contacts", H5P_DEFAULT), H5Gclose, "open contacts");
  EXPECT_EQ(h5::read_doubles(c.get(), "normal_force").size(), 1u);
  EXPECT_EQ(h5::read_doubles(c.get(), "history").size(), 3u);
  h5::Handle w(H5Gopen2(f.get(), "wall_contacts", H5P_DEFAULT), H5Gclose, "open wall contacts");
  EXPECT_EQ(h5::read_int64(w.get(), "wall").size(), 1u);
  fs::remove_all(d);
}

// Snapshots write each contact column in pieces (to hold one piece, not the table): a packing with
// more contacts than a piece holds must read back contact by contact as the probe sees them.
TEST(Snapshot, AContactTableLargerThanOnePieceReadsBackInOrder) {
  test::SystemBuilder b({test::glass()}, "linear", "spring", "none");
  const double r = 1e-3, a = 2 * r - 1e-6;  // a simple cubic lattice, every neighbour touching
  const int n = 26;                          // 26³ = 17 576 grains, ~50 000 contacts
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) b.grain(0, r, {r + x * a, r + y * a, r + z * a});
  b.cube_walls(n * a + r, 0);
  Simulation sim(b.build(), 1e-4);
  sim.setup();
  std::vector<long long> i_ids, j_ids;  // the reader's element type
  std::vector<double> fn;
  for_each_contact(sim.system(), sim.neighbors(), [&](const ContactView& c) {
    if (c.is_wall) return;
    i_ids.push_back(sim.system().particles.id[c.i]);
    j_ids.push_back(sim.system().particles.id[c.j]);
    fn.push_back(c.outcome->normal.total());
  });
  ASSERT_GT(fn.size(), 40000u) << "more contacts than one piece of 32 768 rows";
  const fs::path d = fresh_dir("pieces");
  fs::create_directories(d);
  const std::string path = (d / "s.h5").string();
  write_snapshot(path, sim.system(), sim.neighbors(), "name: pieces");
  h5::Handle f = h5::open_file_readonly(path);
  h5::Handle c(H5Gopen2(f.get(), "contacts", H5P_DEFAULT), H5Gclose, "open contacts");
  EXPECT_EQ(h5::read_int64(c.get(), "i"), i_ids);
  EXPECT_EQ(h5::read_int64(c.get(), "j"), j_ids);
  EXPECT_EQ(h5::read_doubles(c.get(), "normal_force"), fn);  // bit for bit
  EXPECT_EQ(h5::read_doubles(c.get(), "normal").size(), 3 * fn.size());
  fs::remove_all(d);
}

// HDF5 attributes hold at most 64 KB: a scene listing its grains is longer and must still travel
// with the snapshot, whole (found by bench/peers.py, whose scene lists 3600 grains).
TEST(Snapshot, ASceneLongerThanAnAttributeCanHoldTravelsWhole) {
  std::string text = R"(name: long
domain: {min: [-0.05, -0.05, -0.05], max: [0.05, 0.05, 0.05]}
time_step: 1.0e-6
materials: {glass: {density: 2546, young: 62.0e9, poisson: 0.25}}
laws: {normal: linear, tangential: spring}
stages: [{duration: 0.001}]
particles:
  - grains:
)";
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      for (int k = 0; k < 5; ++k)
        text += "      - {position: [" + std::to_string(-0.04 + 0.004 * i) + ", " + std::to_string(-0.04 + 0.004 * j) +
                ", " + std::to_string(-0.04 + 0.004 * k) + "], radius: 1.0e-3, material: glass}\n";
  ASSERT_GT(text.size(), 64u * 1024u);
  Scene scene = load_scene_text(text, "long.yaml");
  Simulation sim(scene.system, scene.skin);
  sim.setup();
  const fs::path d = fresh_dir("long");
  fs::create_directories(d);
  const std::string path = (d / "s.h5").string();
  write_snapshot(path, sim.system(), sim.neighbors(), scene.text);
  const Checkpoint cp = read_checkpoint(path, Comm::self());
  EXPECT_EQ(cp.scene_text, scene.text);
  EXPECT_EQ(cp.grains, 2000);
  fs::remove_all(d);
}

}  // namespace
}  // namespace sable
