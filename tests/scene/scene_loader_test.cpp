// Scene files: what a good one builds, and the message each kind of bad input gets.
#include "sable/scene/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sable/laws/law_registry.hpp"

namespace sable {
namespace {

const char* kMinimal = R"(name: tiny
domain: {min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.03]}
time_step: 1.0e-6
materials:
  glass: {density: 2546, young: 62.0e9, poisson: 0.25}
  steel: {density: 7800, young: 200.0e9, poisson: 0.3}
laws: {normal: hertz, tangential: spring, cohesion: capillary}
interactions:
  - {materials: all, friction: 0.3, bridge_volume: 2.8e-10}
  - {materials: [glass, steel], friction: 0.15}
particles:
  - generate: {count: 20, material: glass, diameter: {min: 2.9e-3, max: 3.1e-3}, region: {box: {min: [-0.008, -0.008, 0.0], max: [0.008, 0.008, 0.02]}}, seed: 3}
  - grains: [{position: [0, 0, 0.025], radius: 1.0e-3, material: glass}]
walls:
  - {name: floor, material: steel, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
stages:
  - {name: settle, duration: 0.01}
  - name: press
    duration: 0.02
    interactions: [{materials: [glass, glass], friction: 0.05}]
    walls: {floor: {velocity: [0, 0, 0.001]}}
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    load_scene_text(text, "bad.yaml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto k = text.find(from);
  EXPECT_NE(k, std::string::npos) << from;
  return text.replace(k, from.size(), to);
}

TEST(SceneLoader, MinimalSceneBuildsMaterialsPairsLawsGrainsWallsAndStages) {
  const Scene s = load_scene_text(kMinimal, "tiny.yaml");
  EXPECT_EQ(s.name, "tiny");
  EXPECT_EQ(s.system.particles.size(), 21u);
  EXPECT_EQ(s.system.walls.size(), 1u);
  EXPECT_EQ(s.system.law_names.normal, "hertz");
  EXPECT_EQ(s.system.laws.pair_history_width(), 4);  // spring ξ (3) + bridge volume (1)
  EXPECT_DOUBLE_EQ(s.base_interactions(0, 0).friction, 0.3);
  EXPECT_DOUBLE_EQ(s.base_interactions(0, 1).friction, 0.15);
  EXPECT_DOUBLE_EQ(s.base_interactions(1, 0).friction, 0.15);
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_DOUBLE_EQ((*s.stages[1].interactions)(0, 0).friction, 0.05);
  EXPECT_DOUBLE_EQ((*s.stages[1].interactions)(0, 1).friction, 0.15);
  EXPECT_TRUE(s.stages[1].wall_motions.count("floor"));
  EXPECT_NEAR(s.skin, 0.1 * 2.9e-3, 0.02e-3);
}

TEST(SceneLoader, EveryLawParameterIsReadFromAnInteractionsEntryAndRefusedOutsideItsRange) {
  const Scene base = load_scene_text(kMinimal, "t.yaml");
  for (const LawParameter& q : law_parameters()) {
    SCOPED_TRACE(std::string(q.key));
    const std::string key = "interactions.1." + std::string(q.key);  // the glass–steel entry
    if (q.number) {
      const double inside = std::isfinite(q.range.hi) ? q.range.lo + 0.3 * (q.range.hi - q.range.lo) : q.range.lo + 0.25;
      const Scene s = load_scene_text(kMinimal, "t.yaml", {key + "=" + std::to_string(inside)});
      EXPECT_NEAR(s.base_interactions(0, 1).*q.number, inside, 1e-6 * std::abs(inside));
      EXPECT_NE(s.base_interactions(0, 1).*q.number, base.base_interactions(0, 1).*q.number);
      EXPECT_EQ(s.base_interactions(0, 0).*q.number, base.base_interactions(0, 0).*q.number);
      EXPECT_NE(error_of(kMinimal, {key + "=" + std::to_string(q.range.lo - 1.0)}).find(std::string(q.key)),
                std::string::npos);
    } else {
      const std::string on = q.word_true.empty() ? "true" : std::string(q.word_true);
      const Scene s = load_scene_text(kMinimal, "t.yaml", {key + "=" + on});
      EXPECT_TRUE(s.base_interactions(0, 1).*q.flag);
      EXPECT_FALSE(s.base_interactions(0, 0).*q.flag);
      EXPECT_NE(error_of(kMinimal, {key + "=maybe"}).find(std::string(q.key)), std::string::npos);
    }
  }
}

TEST(SceneLoader, ASieveCurveIsReadAsADiameterAndRefusedWhenItIsNoCurve) {
  const std::string range = "diameter: {min: 2.9e-3, max: 3.1e-3}";
  const std::string curve = "diameter: {passing: [[1.0e-3, 0], [2.0e-3, 0.5], [5.0e-3, 1]]}";
  const Scene s = load_scene_text(replaced(kMinimal, range, curve), "t.yaml");
  double lo = 1.0, hi = 0.0;
  for (std::size_t i = 0; i + 1 < s.system.particles.size(); ++i) {
    lo = std::min(lo, 2.0 * s.system.particles.radius[i]);
    hi = std::max(hi, 2.0 * s.system.particles.radius[i]);
  }
  EXPECT_GE(lo, 1.0e-3);
  EXPECT_LE(hi, 5.0e-3);
  EXPECT_GT(hi / lo, 1.5);
  auto refused = [&](const std::string& bad, const std::string& says) {
    const std::string e = error_of(replaced(kMinimal, range, bad));
    EXPECT_NE(e.find(says), std::string::npos) << bad << ": " << e;
  };
  refused("diameter: {passing: [[1.0e-3, 0], [1.0e-3, 1]]}", "diameters must rise");
  refused("diameter: {passing: [[1.0e-3, 0], [2.0e-3, 0.7], [3.0e-3, 0.6], [4.0e-3, 1]]}", "may not fall");
  refused("diameter: {passing: [[1.0e-3, 0.1], [2.0e-3, 1]]}", "starts at 0 passing");
  refused("diameter: {passing: [[1.0e-3, 0], [2.0e-3, 0.9]]}", "ends at 1 passing");
  refused("diameter: {passing: [[1.0e-3, 0]]}", "at least 2 points");
  refused("diameter: {passing: [[1.0e-3, 0], [2.0e-3, 1]], min: 1.0e-3}", "min");
}

TEST(SceneLoader, SameSeedGivesSameGrainsAndAnotherSeedOthers) {
  const Scene a = load_scene_text(kMinimal, "a.yaml"), b = load_scene_text(kMinimal, "b.yaml");
  EXPECT_EQ(a.system.particles.position, b.system.particles.position);
  const Scene c = load_scene_text(kMinimal, "c.yaml", {"particles.0.generate.seed=4"});
  EXPECT_NE(a.system.particles.position, c.system.particles.position);
}

TEST(SceneLoader, SetOverridesAnExistingKey) {
  const Scene s = load_scene_text(kMinimal, "t.yaml", {"time_step=5e-7", "stages.1.duration=0.5"});
  EXPECT_DOUBLE_EQ(s.system.dt, 5e-7);
  EXPECT_DOUBLE_EQ(s.stages[1].stop.duration, 0.5);
  EXPECT_NE(s.text.find("5e-7"), std::string::npos);  // the scene as run records the override
}

TEST(SceneLoaderErrors, YamlSyntaxErrorNamesFileAndLine) {
  const auto e = error_of("name: x\ndomain: {min: [0, 0, 0]\n");
  EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax"), std::string::npos) << e;
}

TEST(SceneLoaderErrors, UnknownKeySuggestsTheNearestValidOne) {
  const auto e = error_of(replaced(kMinimal, "time_step:", "time_stp:"));
  EXPECT_NE(e.find("bad.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'time_step'"), std::string::npos) << e;
}

TEST(SceneLoaderErrors, MissingRequiredKeyIsNamed) {
  const auto e = error_of(replaced(kMinimal, "time_step: 1.0e-6\n", ""));
  EXPECT_NE(e.find("missing required key 'time_step'"), std::string::npos) << e;
}

TEST(SceneLoaderErrors, WrongTypeIsReported) {
  const auto e = error_of(replaced(kMinimal, "density: 2546", "density: heavy"));
  EXPECT_NE(e.find("materials.glass.density"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
}

struct OutOfRange {
  const char* from;
  const char* to;
  const char* key;
  const char* label;  // names the instantiated test
};

class SceneLoaderRange : public ::testing::TestWithParam<OutOfRange> {};

TEST_P(SceneLoaderRange, OutOfRangeValueNamesKeyLineAndAllowedRange) {
  const auto c = GetParam();
  const auto e = error_of(replaced(kMinimal, c.from, c.to));
  EXPECT_NE(e.find(c.key), std::string::npos) << e;
  EXPECT_NE(e.find("allowed"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
}

INSTANTIATE_TEST_SUITE_P(
    Values, SceneLoaderRange,
    ::testing::Values(OutOfRange{"density: 2546", "density: -1", "density", "NegativeDensity"},
                      OutOfRange{"poisson: 0.25", "poisson: 0.5", "poisson", "PoissonAtHalf"},
                      OutOfRange{"friction: 0.3", "friction: -0.1", "friction", "NegativeFriction"},
                      OutOfRange{"friction: 0.3,", "friction: 0.3, restitution: 1.5,", "restitution", "RestitutionAboveOne"},
                      OutOfRange{"friction: 0.3,", "friction: 0.3, restitution: 0,", "restitution", "RestitutionZero"},
                      OutOfRange{"bridge_volume: 2.8e-10", "bridge_volume: -1e-9", "bridge_volume", "NegativeBridgeVolume"},
                      OutOfRange{"radius: 1.0e-3", "radius: 0", "radius", "ZeroRadius"},
                      OutOfRange{"time_step: 1.0e-6", "time_step: -1", "time_step", "NegativeTimeStep"},
                      OutOfRange{"count: 20", "count: 0", "count", "ZeroCount"}),
    [](const ::testing::TestParamInfo<OutOfRange>& info) { return std::string(info.param.label); });

TEST(SceneLoader, PartitionBlockEdgeIsReadAndANegativeOneRefusedWithItsRange) {
  const std::string text = std::string(kMinimal) + "parallel: {rebalance_threshold: 1.1, block_edge: 3}\n";
  const Scene s = load_scene_text(text, "par.yaml");
  EXPECT_EQ(s.parallel.block_edge, 3);
  EXPECT_DOUBLE_EQ(s.parallel.rebalance_threshold, 1.1);
  EXPECT_EQ(load_scene_text(kMinimal, "default.yaml").parallel.block_edge, 0);
  const auto e = error_of(std::string(kMinimal) + "parallel: {block_edge: -1}\n");
  EXPECT_NE(e.find("block_edge"), std::string::npos) << e;
  EXPECT_NE(e.find("allowed"), std::string::npos) << e;
}

TEST(SceneLoader, SpeedBalanceIsOffUnlessAskedForAndOutOfRangeValuesAreRefusedWithTheirKey) {
  const Scene none = load_scene_text(kMinimal, "default.yaml");
  EXPECT_EQ(none.parallel.speed_balance.every, 0);
  EXPECT_DOUBLE_EQ(none.parallel.speed_balance.threshold, 1.05);
  const Scene s = load_scene_text(std::string(kMinimal) + "parallel: {speed_balance_every: 250, speed_balance_threshold: 1.1}\n", "par.yaml");
  EXPECT_EQ(s.parallel.speed_balance.every, 250);
  EXPECT_DOUBLE_EQ(s.parallel.speed_balance.threshold, 1.1);
  for (const char* bad : {"speed_balance_every: -1", "speed_balance_threshold: 0.9"}) {
    const auto e = error_of(std::string(kMinimal) + "parallel: {" + bad + "}\n");
    const std::string key = std::string(bad).substr(0, std::string(bad).find(':'));
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_NE(e.find("allowed"), std::string::npos) << e;
  }
}

TEST(SceneLoader, EnergyAccountsAreKeptUnlessTheSceneTurnsThemOffAndANonBooleanIsRefused) {
  EXPECT_TRUE(load_scene_text(kMinimal, "default.yaml").system.energy_accounts);
  const Scene off = load_scene_text(std::string(kMinimal) + "output: {energy_accounts: false}\n", "off.yaml");
  EXPECT_FALSE(off.system.energy_accounts);
  const auto e = error_of(std::string(kMinimal) + "output: {energy_accounts: sometimes}\n");
  EXPECT_NE(e.find("output.energy_accounts"), std::string::npos) << e;
}

TEST(SceneLoader, DiametersUniformByMassGiveMostlySmallGrains) {
  const Scene s = load_scene_text(replaced(kMinimal, "diameter: {min: 2.9e-3, max: 3.1e-3}",
                                           "diameter: {min: 0.6e-3, max: 3.0e-3, by: mass}"),
                                  "graded.yaml");
  const auto& p = s.system.particles;
  ASSERT_EQ(p.size(), 21u);
  int small = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] >= 20) continue;  // the one listed grain
    const double d = 2 * p.radius[i];
    EXPECT_GE(d, 0.6e-3);
    EXPECT_LE(d, 3.0e-3);
    if (d < 1.8e-3) ++small;
  }
  // By number, the lower half of the diameter range holds 1 − (1/1.8² − 1/3²)/(1/0.6² − 1/3²) ≈ 85 %
  // of the grains (half by number would be 10 of 20).
  EXPECT_GE(small, 14);
}

TEST(SceneLoaderErrors, AnUnknownSizeWeightingNamesTheAllowedOnes) {
  const auto e = error_of(replaced(kMinimal, "max: 3.1e-3}", "max: 3.1e-3, by: volume}"));
  EXPECT_NE(e.find("by"), std::string::npos) << e;
  EXPECT_NE(e.find("allowed: number, mass"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
}

TEST(SceneLoaderErrors, UnknownLawListsTheKnownOnes) {
  const auto e = error_of(replaced(kMinimal, "normal: hertz", "normal: herz"));
  EXPECT_NE(e.find("unknown law 'herz'"), std::string::npos) << e;
  EXPECT_NE(e.find("linear, hertz"), std::string::npos) << e;
}

TEST(SceneLoaderErrors, UnknownMaterialSuggestsOne) {
  const auto e2 = error_of(replaced(kMinimal, "{name: floor, material: steel", "{name: floor, material: stel"));
  EXPECT_NE(e2.find("did you mean 'steel'"), std::string::npos) << e2;
}

TEST(SceneLoaderErrors, GrainsOutsideTheWallsAreRefused) {
  const auto e = error_of(replaced(kMinimal, "position: [0, 0, 0.025]", "position: [0, 0, -0.005]"));
  EXPECT_NE(e.find("overlaps wall 'floor'"), std::string::npos) << e;
}

TEST(SceneLoaderErrors, EmptySampleIsRefused) {
  std::string t = replaced(kMinimal, "count: 20", "count: 1");
  t = replaced(t, "  - grains: [{position: [0, 0, 0.025], radius: 1.0e-3, material: glass}]\n", "");
  t = replaced(t, "  - generate:", "  - grains: []\n  #");
  const auto e = error_of(t);
  EXPECT_NE(e.find("no grains"), std::string::npos) << e;
}

// Beyond random close packing the count is refused before placing anything; below it, but beyond
// what random insertion reaches (~0.3), after the attempts, with how many were placed.
TEST(SceneLoaderErrors, TooManyGrainsForTheRegionSaysHowManyFit) {
  const auto over = error_of(replaced(kMinimal, "count: 20", "count: 5000"));
  EXPECT_NE(over.find("do not fit in the region (at most 257"), std::string::npos) << over;
  const auto dense = error_of(replaced(kMinimal, "count: 20", "count: 200"));
  EXPECT_NE(dense.find("could place only"), std::string::npos) << dense;
}

TEST(SceneLoaderErrors, SetOfAMisspeltKeyIsRefusedByNameAndAnAbsentIndexToo) {
  const auto e = error_of(kMinimal, {"time_stepp=1e-7"});
  EXPECT_NE(e.find("--set added time_stepp"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'time_step'"), std::string::npos) << e;
  const auto e2 = error_of(kMinimal, {"parallel.rebalance_treshold=1.1"});
  EXPECT_NE(e2.find("key 'parallel.rebalance_treshold'"), std::string::npos) << e2;
  EXPECT_NE(e2.find("did you mean 'rebalance_threshold'"), std::string::npos) << e2;
  const auto e3 = error_of(kMinimal, {"stages.7.duration=1"});
  EXPECT_NE(e3.find("index 7 does not exist"), std::string::npos) << e3;
  const auto e4 = error_of(kMinimal, {"parallel.rebalance_threshold=0.5"});  // below its range [1, inf)
  EXPECT_NE(e4.find("rebalance_threshold"), std::string::npos) << e4;
  EXPECT_NE(e4.find("--set added parallel.rebalance_threshold"), std::string::npos) << e4;
  EXPECT_NE(error_of(kMinimal, {"parallel..block_edge=2"}).find("empty key"), std::string::npos);
  EXPECT_NE(error_of(kMinimal, {"parallel.=2"}).find("empty key"), std::string::npos);
  EXPECT_NE(error_of(kMinimal, {".skin=2e-4"}).find("empty key"), std::string::npos);
}

TEST(SceneLoader, SetGivesAKeyTheFileLeavesAtItsDefaultAValueAndTheSavedSceneHoldsIt) {
  const Scene plain = load_scene_text(kMinimal, "tiny.yaml");
  const Scene set = load_scene_text(kMinimal, "tiny.yaml", {"parallel.rebalance_threshold=1.02", "skin=2.5e-4"});
  EXPECT_NE(plain.parallel.rebalance_threshold, 1.02);
  EXPECT_EQ(set.parallel.rebalance_threshold, 1.02);
  EXPECT_EQ(set.skin, 2.5e-4);
  EXPECT_NE(set.text.find("rebalance_threshold: 1.02"), std::string::npos) << set.text;
  // The saved scene reads back to the same values with no --set.
  const Scene again = load_scene_text(set.text, "again.yaml");
  EXPECT_EQ(again.parallel.rebalance_threshold, 1.02);
  EXPECT_EQ(again.skin, 2.5e-4);
}

TEST(SceneLoaderErrors, UnknownWallInAStageIsRefused) {
  const auto e = error_of(replaced(kMinimal, "walls: {floor:", "walls: {flor:"));
  EXPECT_NE(e.find("did you mean 'floor'"), std::string::npos) << e;
}

}  // namespace
}  // namespace sable
