// `sable run --restart SNAPSHOT` as a user meets it: the continued run ends in the bits of the
// run that never stopped (final snapshot compared field by field), and every bad restart file is
// refused with exit code 2 and a message naming the file and the reason.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "sable/io/hdf5_handle.hpp"
#include "sable/io/parallel_h5.hpp"
#include "support/run_sable.hpp"

namespace sable {
namespace {

namespace fs = std::filesystem;

using test::Outcome;
Outcome run_sable(const std::string& args) { return test::run_sable(args + " --no-progress"); }

// Two stages, the second with a load-controlled lid; wet grains; a snapshot every 1500 steps.
const std::string kSceneFile = std::string(SABLE_SOURCE_DIR) + "/tests/data/two_stages.yaml";

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class RestartCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sable_restart_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    scene_ = (dir_ / "restart.yaml").string();
    std::ofstream(scene_) << file_text(kSceneFile);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& p) const { return (dir_ / p).string(); }
  fs::path dir_;
  std::string scene_;
};

// Every particle field of a snapshot, keyed by grain id, as raw bytes.
std::map<std::string, std::map<long long, std::vector<double>>> fields(const std::string& file) {
  h5::Handle f = h5::open_file_readonly(file);
  h5::Handle g = h5::open_group(f.get(), "particles");
  const auto ids = h5::read_int64(g.get(), "id");
  std::map<std::string, std::map<long long, std::vector<double>>> out;
  for (const char* name : {"position", "velocity", "angular_velocity", "force", "torque", "water", "work_tangential"}) {
    const auto v = h5::read_doubles(g.get(), name);
    const std::size_t cols = v.size() / ids.size();
    for (std::size_t k = 0; k < ids.size(); ++k)
      out[name][ids[k]] = std::vector<double>(v.begin() + static_cast<long>(k * cols), v.begin() + static_cast<long>((k + 1) * cols));
  }
  return out;
}

TEST_F(RestartCli, ContinuedRunEndsInTheBitsOfTheUninterruptedOne) {
  const auto whole = run_sable("run " + scene_ + " --out " + path("whole"));
  ASSERT_EQ(whole.code, 0) << whole.output;
  // From inside stage 1, from inside stage 2 (lid under load control).
  for (const char* snap : {"step_0000004500.h5", "step_0000007500.h5"}) {
    const std::string out = path(std::string("cont-") + snap);
    const auto cont = run_sable("run --restart " + path("whole/snapshots/") + snap + " --out " + out);
    ASSERT_EQ(cont.code, 0) << cont.output;
    const auto a = fields(path("whole/snapshots/step_0000012000.h5"));
    const auto b = fields(out + "/snapshots/step_0000012000.h5");
    for (const auto& [name, by_id] : a) EXPECT_TRUE(by_id == b.at(name)) << name << " differs after restarting from " << snap;
  }
}

TEST_F(RestartCli, BadRestartFilesAreRefusedWithTheReason) {
  ASSERT_EQ(run_sable("run " + scene_ + " --out " + path("whole")).code, 0);
  const std::string good = path("whole/snapshots/step_0000004500.h5");

  auto refused = [&](const std::string& args, const std::string& reason) {
    const auto o = run_sable(args);
    EXPECT_EQ(o.code, 2) << args << "\n" << o.output;
    EXPECT_NE(o.output.find(reason), std::string::npos) << args << "\n" << o.output;
  };
  refused("run --restart " + path("nope.h5"), "no such file");
  // Truncated: the first half of a snapshot.
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(path("half.h5"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  refused("run --restart " + path("half.h5"), "half.h5");
  std::ofstream(path("text.h5")) << "not hdf5";
  refused("run --restart " + path("text.h5"), "not a readable HDF5 file");
  // Another version: the same snapshot with its version attribute changed.
  fs::copy_file(good, path("old.h5"));
  {
    h5::Handle f(H5Fopen(path("old.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose, "open");
    H5Adelete(f.get(), "version");
    h5::write_attribute(f.get(), "version", std::string("0.0.1"));
  }
  refused("run --restart " + path("old.h5"), "written by sable 0.0.1");
  // Another scene given with the snapshot.
  std::string other = file_text(kSceneFile);
  other.replace(other.find("friction: 0.3"), 13, "friction: 0.4");
  std::ofstream(path("other.yaml")) << other;
  refused("run " + path("other.yaml") + " --restart " + good, "another scene");
  refused("run --restart " + good + " --set stages.0.duration=1", "--set cannot change");
  // The last snapshot of a finished run: nothing left to do.
  refused("run --restart " + path("whole/snapshots/step_0000012000.h5"), "had finished");
  // The results folder of the first run is untouched by all of this.
  EXPECT_TRUE(fs::exists(good));
  EXPECT_FALSE(fs::exists(path("whole/snapshots/step_0000004500.h5.tmp")));
}

}  // namespace
}  // namespace sable
