// The table of bad input of docs/reliability.md, each through the sable executable as a user meets
// it: exit code 2 (not a crash: no signal, no 5 "unexpected error"), a message naming the file, the
// key or line and what is allowed, and no results folder left behind.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_sable.hpp"

namespace {

namespace fs = std::filesystem;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kSource = SABLE_SOURCE_DIR;
const std::string kTwoStages = read(kSource + "/tests/data/two_stages.yaml");

struct BadInput {
  const char* label;     // names the instantiated test
  const char* from;      // text of tests/data/two_stages.yaml to replace ("" = none)
  const char* to;
  const char* args;      // extra command-line arguments
  std::vector<const char*> says;  // fragments the message must hold
};

class BadInputTable : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTable, IsRefusedWithExitTwoAndAMessageNamingWhereAndWhatIsAllowed) {
  const BadInput c = GetParam();
  const fs::path dir = fs::temp_directory_path() / ("sable_bad_" + std::string(c.label) + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string text = kTwoStages;
  if (*c.from) {
    const auto k = text.find(c.from);
    ASSERT_NE(k, std::string::npos) << c.from;
    text.replace(k, std::string(c.from).size(), c.to);
  }
  const std::string scene = (dir / "bad.yaml").string();
  std::ofstream(scene) << text;
  const fs::path out = dir / "out";
  const auto o = sable::test::run_sable("run " + scene + " --no-progress --out " + out.string() + " " + c.args);
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("sable: error: "), std::string::npos) << o.output;
  for (const char* s : c.says) EXPECT_NE(o.output.find(s), std::string::npos) << "missing '" << s << "' in: " << o.output;
  EXPECT_FALSE(fs::exists(out)) << "a refused run left a results folder";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Scene, BadInputTable,
    ::testing::Values(
        BadInput{"YamlSyntax", "domain: {min: [-0.012,", "domain: {min: [[-0.012,", "", {"bad.yaml:4:", "YAML syntax error"}},
        BadInput{"UnknownKey", "time_step:", "time_stepp:", "", {"bad.yaml:", "did you mean 'time_step'"}},
        BadInput{"WrongType", "density: 2546", "density: heavy", "", {"bad.yaml:", "density", "expected a number"}},
        BadInput{"MissingKey", "time_step: 1.0e-6\n", "", "", {"bad.yaml", "time_step"}},
        BadInput{"RadiusZero", "diameter: {min: 1.8e-3", "diameter: {min: 0", "", {"bad.yaml:", "diameter", "allowed"}},
        BadInput{"DensityNegative", "density: 2546", "density: -2546", "", {"bad.yaml:", "density", "allowed"}},
        BadInput{"FrictionNegative", "friction: 0.3", "friction: -0.3", "", {"bad.yaml:", "friction", "allowed"}},
        BadInput{"RestitutionAboveOne", "restitution: 0.5", "restitution: 1.2", "", {"bad.yaml:", "restitution", "allowed"}},
        BadInput{"RestitutionZero", "restitution: 0.5", "restitution: 0", "", {"bad.yaml:", "restitution", "allowed"}},
        BadInput{"PoissonHalf", "poisson: 0.25", "poisson: 0.5", "", {"bad.yaml:", "poisson", "allowed"}},
        BadInput{"PoissonMinusOne", "poisson: 0.25", "poisson: -1", "", {"bad.yaml:", "poisson", "allowed"}},
        BadInput{"WaterNegative", "bridge_volume: 5.0e-11", "bridge_volume: -5.0e-11", "", {"bad.yaml:", "bridge_volume", "allowed"}},
        BadInput{"TimeStepUnstable", "time_step: 1.0e-6", "time_step: 1.0e-4", "", {"bad.yaml", "time_step", "stable limit"}},
        BadInput{"GrainsOverlap", "walls:\n", "  - grains: [{position: [0, 0, 0.0265], radius: 1.0e-3, material: glass}, {position: [0.0015, 0, 0.0265], radius: 1.0e-3, material: glass}]\nwalls:\n",
                 "", {"bad.yaml", "overlap by", "allowed: 1% of the smaller radius"}},
        BadInput{"GrainOutsideTheWalls", "walls:\n", "  - grains: [{position: [0, 0, -0.0005], radius: 1.0e-3, material: glass}]\nwalls:\n",
                 "", {"bad.yaml", "overlaps wall 'bottom'", "allowed"}},
        BadInput{"GrainOutsideTheDomain", "walls:\n", "  - grains: [{position: [0, 0, 0.05], radius: 1.0e-3, material: glass}]\nwalls:\n",
                 "", {"bad.yaml", "outside the domain"}},
        BadInput{"EmptySample", "count: 300", "count: 0", "", {"bad.yaml:", "count", "allowed"}},
        BadInput{"UnknownLaw", "normal: linear", "normal: lineal", "", {"bad.yaml:", "unknown law 'lineal'", "linear, hertz"}},
        BadInput{"GuardOutOfRange", "output:", "guard: {max_travel: 2}\noutput:", "", {"bad.yaml:", "max_travel", "allowed"}},
        BadInput{"SetOfAMisspeltKey", "", "", "--set time_stepp=1e-7", {"--set", "did you mean 'time_step'"}},
        BadInput{"SetOutOfRange", "", "", "--set stages.0.duration=-1", {"duration", "allowed"}},
        BadInput{"DensityInfinite", "density: 2546", "density: inf", "", {"bad.yaml:", "density", "not finite", "allowed finite > 0"}},
        BadInput{"DensityEmpty", "density: 2546", "density:", "", {"bad.yaml:", "density", "got an empty value"}},
        BadInput{"DensityNaN", "density: 2546", "density: nan", "", {"bad.yaml:", "density", "not finite"}},
        BadInput{"DensityBeyondADouble", "density: 2546", "density: 1e400", "", {"bad.yaml:", "density", "beyond a double"}},
        BadInput{"DomainInfinite", "domain: {min: [-0.012,", "domain: {min: [-inf,", "", {"bad.yaml:", "domain.min.0", "not finite"}},
        BadInput{"GravityNaN", "", "", "--set gravity=[0,0,nan]", {"gravity", "not finite"}},
        BadInput{"DurationOverflowsTheStepCount", "", "", "--set stages.0.duration=1e300", {"duration", "at most 1e12 steps"}},
        BadInput{"DuplicateKey", "time_step: 1.0e-6\n", "time_step: 1.0e-6\ntime_step: -1\n", "", {"bad.yaml:", "time_step", "key given twice"}},
        BadInput{"RunNameLeavesResults", "", "", "--set name=../../escaped", {"name", "'..'"}},
        BadInput{"RunNameWithASeparator", "", "", "--set name=a/b", {"name", "'/'"}},
        BadInput{"LongValueIsQuotedShort", "", "", "--set stages.0.duration=x0123456789012345678901234567890123456789012345678901234567890123456789012345678901234567890123456789",
                 {"duration", "characters)"}}),
    [](const ::testing::TestParamInfo<BadInput>& info) { return std::string(info.param.label); });

// What is not a regular file is refused before it is opened: a pipe would block, a device be read
// without end, a folder read as nothing.
TEST(BadInput, AScenePathThatIsAPipeADeviceOrAFolderIsRefusedAtOnce) {
  const fs::path dir = fs::temp_directory_path() / ("sable_bad_files_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string fifo = (dir / "scene.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {fifo, std::string("/dev/zero"), dir.string()}) {
    const auto start = std::chrono::steady_clock::now();
    const auto o = sable::test::run_sable("check " + path);
    EXPECT_EQ(o.code, 2) << o.output;
    EXPECT_NE(o.output.find(path + ": the scene file is"), std::string::npos) << o.output;
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10)) << path;
  }
  fs::remove_all(dir);
}

TEST(BadInput, DirectShearTargetSolidFractionAboveRandomClosePackingIsRefused) {
  const auto o = sable::test::run_sable("check " + kSource +
                                        "/scenes/casagrande.yaml --set direct_shear.preparation.target_solid_fraction=0.7");
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("target_solid_fraction"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("0.64"), std::string::npos) << o.output;
}

TEST(BadInput, AGrainCountBeyondTheMemoryAvailableIsRefusedWithTheFiguresBeforeAllocating) {
  // 1e8 grains in a region that holds them (1 m³ of 1 mm grains): only the memory stops them, at
  // once; SABLE_MEMORY_MIB stands for a small machine.
  const std::string scene = kSource + "/tests/data/two_stages.yaml";
  const std::string big = " --set particles.0.generate.count=100000000 --set particles.0.generate.region.box.min=[0,0,0]"
                          " --set particles.0.generate.region.box.max=[1,1,1] --set domain.max=[1,1,1]";
  const auto t0 = std::chrono::steady_clock::now();
  const auto o = sable::test::run_sable_command("SABLE_MEMORY_MIB=1024 " + std::string(SABLE_BINARY) + " check " + scene + big);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  EXPECT_EQ(o.code, 2) << o.output;
  for (const char* s : {"particles.0.generate.count", "100000000 grains need at least", "GiB", "bytes a grain",
                        "1 GiB available", "SABLE_MEMORY_MIB"})
    EXPECT_NE(o.output.find(s), std::string::npos) << "missing '" << s << "' in: " << o.output;
  const auto shear = sable::test::run_sable_command("SABLE_MEMORY_MIB=1 " + std::string(SABLE_BINARY) + " check " +
                                                    kSource + "/scenes/casagrande.yaml");
  EXPECT_EQ(shear.code, 2) << shear.output;
  EXPECT_NE(shear.output.find("direct_shear.sample.count"), std::string::npos) << shear.output;
  const auto bad = sable::test::run_sable_command("SABLE_MEMORY_MIB=lots " + std::string(SABLE_BINARY) + " check " + scene);
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("SABLE_MEMORY_MIB=lots: expected a whole number of MiB"), std::string::npos) << bad.output;
}

TEST(BadInput, UnknownFlagIsRefusedWithExitTwoWithoutRunning) {
  const auto o = sable::test::run_sable("run " + kSource + "/tests/data/two_stages.yaml --steps 10");
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("--steps"), std::string::npos) << o.output;
}

// A shear time step above the stable limit: run refuses it before the preparation, and check
// with the same message.
TEST(BadInput, CheckRefusesTheUnstableShearTimeStepThatRunRefuses) {
  const std::string args = kSource + "/scenes/casagrande.yaml --set direct_shear.shear.time_step=1e-4";
  const auto check = sable::test::run_sable("check " + args);
  EXPECT_EQ(check.code, 2) << check.output;
  EXPECT_NE(check.output.find("direct_shear.shear.time_step"), std::string::npos) << check.output;
  EXPECT_NE(check.output.find("stable limit"), std::string::npos) << check.output;
}

TEST(BadInput, CompareNamesItselfWhenASnapshotIsMissing) {
  const auto o = sable::test::run_sable("compare /nonexistent/a.h5 /nonexistent/b.h5");
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("compare /nonexistent/a.h5: no such file"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("--restart"), std::string::npos) << o.output;
}

TEST(BadInput, AnUnknownCommandIsNamedWithTheCommandsThereAre) {
  const auto o = sable::test::run_sable("rnu scene.yaml");
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("unknown command 'rnu'"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("run, check, compare"), std::string::npos) << o.output;
}

TEST(BadInput, AnOutputFolderThatCannotBeCreatedIsNamed) {
  const fs::path file = fs::temp_directory_path() / ("sable_bad_file_" + std::to_string(::getpid()));
  std::ofstream(file) << "a file, not a folder";
  const auto o = sable::test::run_sable("run " + kSource + "/tests/data/two_stages.yaml --no-progress --out " +
                                        (file / "run").string());
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("cannot create the folder"), std::string::npos) << o.output;
  EXPECT_EQ(read(file.string()), "a file, not a folder");
  fs::remove(file);
}

}  // namespace
