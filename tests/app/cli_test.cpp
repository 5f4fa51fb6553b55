// The command line as a user meets it: exit codes, messages, results folders, the demo scene.
#include <gtest/gtest.h>

#include "support/run_sable.hpp"
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

using sable::test::Outcome;
Outcome sable(const std::string& args) { return sable::test::run_sable(args); }

const std::string kDemo = std::string(SABLE_SOURCE_DIR) + "/scenes/settle.yaml";

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sable_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(Cli, VersionAndHelpExitZero) {
  EXPECT_EQ(sable("--version").code, 0);
  const auto h = sable("run --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("--set"), std::string::npos);
}

TEST(Cli, UnknownFlagIsAnErrorNotACrash) {
  const auto o = sable("run " + kDemo + " --frobnicate");
  EXPECT_NE(o.code, 0);
  EXPECT_LT(o.code, 128);
  EXPECT_NE(o.output.find("frobnicate"), std::string::npos) << o.output;
}

TEST(Cli, MissingSceneFileIsNamed) {
  const auto o = sable("run /nonexistent/scene.yaml");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.output.find("/nonexistent/scene.yaml"), std::string::npos) << o.output;
}

TEST(Cli, SetOfAKeyNoSceneHasIsRefusedByName) {
  const auto o = sable("check " + kDemo + " --set stages.0.duraton=1");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.output.find("did you mean 'duration'"), std::string::npos) << o.output;
}

TEST(Cli, CheckReportsTheStudyTimeStepAsStable) {
  const auto o = sable("check " + kDemo);
  EXPECT_EQ(o.code, 0) << o.output;
  EXPECT_NE(o.output.find("Rayleigh step"), std::string::npos);
  EXPECT_NE(o.output.find("steps per contact"), std::string::npos);
}

TEST(Cli, RunRefusesATimeStepAboveTheStableLimitUnlessTold) {
  const fs::path d = scratch("unstable");
  const auto o = sable("run " + kDemo + " --set time_step=2e-5 --out " + d.string());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.output.find("above the stable limit"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(d / "series.csv"));
  fs::remove_all(d);
}

TEST(Cli, CheckGivesTheRefusalOfRunForATimeStepAboveTheStableLimitWithExitThree) {
  const fs::path d = scratch("unstable-check");
  const auto run = sable("run " + kDemo + " --set time_step=2e-5 --out " + d.string());
  const auto check = sable("check " + kDemo + " --set time_step=2e-5");
  EXPECT_EQ(check.code, 3) << check.output;
  const auto at = run.output.find("sable: error: ");
  ASSERT_NE(at, std::string::npos) << run.output;
  const std::string refusal = run.output.substr(at, run.output.find('\n', at) - at);
  EXPECT_NE(check.output.find(refusal), std::string::npos) << "check lacks run's refusal\n" << refusal << "\nin\n"
                                                           << check.output;
  fs::remove_all(d);
}

TEST(Cli, AFolderWithResultsIsNeverOverwritten) {
  const fs::path d = scratch("keep");
  fs::create_directories(d);
  std::ofstream(d / "series.csv") << "earlier run";
  const auto o = sable("run " + kDemo + " --set stages.0.duration=1e-5 --out " + d.string());
  EXPECT_EQ(o.code, 2);
  std::ifstream in(d / "series.csv");
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_EQ(s.str(), "earlier run");
  EXPECT_NE(o.output.find("holds an earlier run"), std::string::npos) << o.output;
  fs::remove_all(d);
}

TEST(Cli, AFolderOfTheUsersOwnFilesIsLeftAsItIsAndNotCalledAnEarlierRun) {
  const fs::path d = scratch("own");
  fs::create_directories(d);
  std::ofstream(d / "notes.txt") << "mine";
  const auto o = sable("run " + kDemo + " --set stages.0.duration=1e-5 --out " + d.string());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.output.find("the folder is not empty"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("earlier run"), std::string::npos) << o.output;
  EXPECT_TRUE(fs::exists(d / "notes.txt"));
  fs::remove_all(d);
}

TEST(Cli, ShortDemoRunWritesSeriesSnapshotAndScene) {
  const fs::path d = scratch("demo");
  const auto o = sable("run " + kDemo + " --set stages.0.duration=2e-3 --no-progress --out " + d.string());
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_TRUE(fs::exists(d / "scene.yaml"));
  std::ifstream in(d / "series.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("step [-],time [s],stage [-],kinetic_energy [J]", 0), 0u) << header;
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_GE(rows, 1);
  int snaps = 0;
  for (const auto& e : fs::directory_iterator(d / "snapshots")) snaps += e.path().extension() == ".h5";
  EXPECT_EQ(snaps, 1);
  fs::remove_all(d);
}

// The figure a user compares with LAMMPS' "Loop time": the stepping loop alone, within the whole
// run, and every named phase's share of it, the shares adding up to at most the loop.
TEST(Cli, RunReportsTheSteppingLoopTimeAndEachPhaseShareOfIt) {
  const fs::path d = scratch("loop");
  const auto o = sable("run " + kDemo + " --set stages.0.duration=2e-3 --no-progress --out " + d.string());
  ASSERT_EQ(o.code, 0) << o.output;
  long long steps = 0, grains = 0;
  double wall = 0.0, loop = 0.0, rate = 0.0;
  const auto at = o.output.find("done: ");
  ASSERT_NE(at, std::string::npos) << o.output;
  ASSERT_EQ(std::sscanf(o.output.c_str() + at, "done: %lld steps in %lf s (stepping loop %lf s), %lf particle-steps/s, %lld grains",
                        &steps, &wall, &loop, &rate, &grains),
            5)
      << o.output;
  EXPECT_GT(steps, 0);
  EXPECT_GT(loop, 0.0);
  EXPECT_LE(loop, wall + 0.01);  // both printed to 0.01 s
  const auto shares = o.output.find("stepping loop on rank 0:");
  ASSERT_NE(shares, std::string::npos) << o.output;
  double sum = 0.0;
  for (const char* phase : {"integrate", "guard", "neighbor", "exchange", "contact_forces", "measure", "output"}) {
    const auto k = o.output.find(std::string(" ") + phase + " ", shares);
    ASSERT_NE(k, std::string::npos) << phase << " missing in: " << o.output;
    sum += std::atof(o.output.c_str() + k + std::string(phase).size() + 2);
  }
  EXPECT_GT(sum, 0.0);
  EXPECT_LE(sum, 100.5);
  fs::remove_all(d);
}

// --step-times: a row per step of the stepping loop, each phase's seconds, and the rows adding up
// to the loop's phases as the run reports them (within their rounding, the report's 0.1 %).
TEST(Cli, StepTimesGiveEachStepsPhaseSecondsAddingUpToTheLoop) {
  const fs::path d = scratch("step_times");
  const auto o = sable("run " + kDemo + " --set stages.0.duration=2e-3 --no-progress --step-times --out " + d.string());
  ASSERT_EQ(o.code, 0) << o.output;
  long long steps = 0;
  double loop = 0.0;
  ASSERT_EQ(std::sscanf(o.output.c_str() + o.output.find("done: "), "done: %lld steps in %*f s (stepping loop %lf s)", &steps, &loop), 2)
      << o.output;
  std::ifstream in(d / "step_times.rank0.csv");
  std::string comment, header;
  std::getline(in, comment);
  std::getline(in, header);
  EXPECT_EQ(comment.rfind("# sable run --step-times", 0), 0u) << comment;
  EXPECT_EQ(header, "step,integrate,guard,neighbor,exchange,contact_forces,measure,output");
  long long rows = 0;
  double contact = 0.0, all = 0.0;
  for (std::string line; std::getline(in, line);) {
    ++rows;
    std::istringstream cells(line);
    std::string cell;
    std::getline(cells, cell, ',');
    EXPECT_EQ(std::stoll(cell), rows);
    for (int k = 0; std::getline(cells, cell, ','); ++k) {
      const double s = std::stod(cell);
      EXPECT_GE(s, 0.0);
      all += s;
      if (k == 4) contact += s;
    }
  }
  EXPECT_EQ(rows, steps);
  EXPECT_GT(contact, 0.0);
  EXPECT_LE(all, loop + 0.01);  // the loop also holds the series rows, between the steps
  const auto share = o.output.find(" contact_forces ", o.output.find("stepping loop on rank 0:"));
  ASSERT_NE(share, std::string::npos) << o.output;
  EXPECT_NEAR(100.0 * contact / loop, std::atof(o.output.c_str() + share + 16), 0.2 + 0.01 / loop * 100.0);
  fs::remove_all(d);
}

TEST(Cli, StepTimesAreRefusedForADirectShearSceneBeforeAnythingRuns) {
  const fs::path d = scratch("shear_step_times");
  const auto o = sable("run " + std::string(SABLE_SOURCE_DIR) + "/scenes/casagrande.yaml --step-times --no-progress --out " + d.string());
  EXPECT_NE(o.code, 0);
  EXPECT_NE(o.output.find("--step-times is not available for direct_shear scenes"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(d));
}

}  // namespace

namespace {

// A grain thrown at 2 m/s onto a floor of 10 N/m: its centre goes through (the overlap it would
// need, damped, is over 2 mm, more than its radius).
const char* kThroughTheFloor = R"(name: through
domain: {min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.01]}
time_step: 1.0e-6
materials:
  glass: {density: 2546, young: 62.0e9, poisson: 0.25}
laws: {normal: linear, tangential: spring, cohesion: none}
interactions:
  - {materials: all, friction: 0.3, normal_stiffness: 10}
particles:
  - grains: [{position: [0, 0, 0.003], radius: 1.5e-3, material: glass, velocity: [0, 0, -2]}]
walls:
  - {name: floor, material: glass, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
stages:
  - {name: fall, duration: 0.01}
output: {series_every: 100, snapshot_every: 0}
)";

TEST(Cli, AGrainThroughAWallStopsTheRunWithItsIdAndADiagnosticSnapshot) {
  const fs::path d = scratch("through");
  fs::create_directories(d);
  std::ofstream(d / "through.yaml") << kThroughTheFloor;
  const auto o = sable("run " + (d / "through.yaml").string() + " --no-progress --out " + (d / "out").string());
  EXPECT_EQ(o.code, 4) << o.output;
  EXPECT_NE(o.output.find("particle 0 "), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("past the surface of wall 'floor'"), std::string::npos) << o.output;
  const auto at = o.output.find("diagnostic snapshot of the failed step: ");
  ASSERT_NE(at, std::string::npos) << o.output;
  std::string path = o.output.substr(at + std::string("diagnostic snapshot of the failed step: ").size());
  path = path.substr(0, path.find('\n'));
  ASSERT_TRUE(fs::exists(path)) << path;
  EXPECT_TRUE(fs::exists(d / "out" / "series.csv"));  // what the run did up to the failure is kept
  EXPECT_EQ(sable("compare " + path + " " + path).code, 0);  // a complete snapshot
  const auto r = sable("run --restart " + path + " --no-progress --out " + (d / "again").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("a diagnostic snapshot of a failed step"), std::string::npos) << r.output;
  fs::remove_all(d);
}

}  // namespace
