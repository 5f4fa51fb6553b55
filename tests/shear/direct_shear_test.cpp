#include "sable/shear/direct_shear.hpp"

#include <gtest/gtest.h>
#include <algorithm>
#include <iterator>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "sable/shear/sample_file.hpp"

namespace sable {
namespace {

const std::string kScene = std::string(SABLE_SOURCE_DIR) + "/scenes/casagrande.yaml";
const std::string kWetScene = std::string(SABLE_SOURCE_DIR) + "/scenes/casagrande-coh1.yaml";

// The shipped scene shrunk to a few hundred grains, prepared once with a fixed friction.
DirectShearScene small_scene(std::vector<std::string> extra = {}, const std::string& scene = kScene) {
  std::vector<std::string> sets = {"direct_shear.sample.count=250",        "direct_shear.box.diameter=0.025",
                                   "direct_shear.box.height=0.06",         "direct_shear.shear.displacement=0.6e-3",
                                   "direct_shear.shear.velocity=0.05",     "direct_shear.equilibrium.kinetic_ratio=1.0e-3",
                                   "direct_shear.preparation.compaction_speed=0.2",
                                   "direct_shear.preparation.target_solid_fraction=none",
                                   "direct_shear.preparation.friction=0.1",
                                   "output.series_every=500"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return load_direct_shear(scene, sets);
}

TEST(PreparationSearch, LinearSolidFractionIsHitOnTheThirdTrial) {
  int calls = 0;
  auto c = [&](double mu) {
    ++calls;
    return 0.63 - 0.1 * mu;
  };
  const auto k = search_preparation_friction(0.61, 1e-4, 10, 0.3, 1.0, c, "test");
  EXPECT_EQ(k, 2u);  // real friction, none, then the secant lands on μ = 0.2
  EXPECT_EQ(calls, 3);
}

TEST(PreparationSearch, CurvedResponseConvergesWithinTolerance) {
  double last = 0.0;
  auto c = [&](double mu) {
    last = 0.64 - 0.08 * std::sqrt(mu / 0.3);  // steep near μ = 0, as packings are
    return last;
  };
  search_preparation_friction(0.625, 1e-4, 20, 0.3, 1.0, c, "test");
  EXPECT_NEAR(last, 0.625, 1e-4);
}

TEST(PreparationSearch, TargetAboveTheDensestPackingNamesTheReachableRange) {
  auto c = [](double mu) { return 0.60 - 0.05 * mu; };
  try {
    search_preparation_friction(0.63, 1e-3, 10, 0.3, 1.0, c, "scene.yaml: key 'target'");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("scene.yaml: key 'target'"), std::string::npos) << m;
    EXPECT_NE(m.find("densest"), std::string::npos) << m;
    EXPECT_NE(m.find("allowed: 0.5850 to 0.6000"), std::string::npos) << m;  // real friction, none
  }
}

TEST(PreparationSearch, NoHitWithinTheTrialsIsAnErrorNotASilentResult) {
  auto c = [](double mu) { return mu < 0.15 ? 0.62 : 0.58; };  // a jump over the target
  EXPECT_THROW(search_preparation_friction(0.60, 1e-3, 6, 0.3, 1.0, c, "test"), RunError);
}

// A packing already denser than the target at the real friction: the search raises the friction
// above the real one (the loose end), as the study's "altering" allows either way.
TEST(PreparationSearch, TooDenseAtTheRealFrictionSearchesAboveIt) {
  std::vector<double> tried;
  auto c = [&](double mu) {
    tried.push_back(mu);
    return 0.61 - 0.04 * mu;
  };
  search_preparation_friction(0.594, 1e-4, 10, 0.3, 1.0, c, "test");
  ASSERT_GE(tried.size(), 3u);
  EXPECT_EQ(tried[1], 1.0);
  EXPECT_NEAR(0.61 - 0.04 * tried.back(), 0.594, 1e-4);
}

TEST(SampleFile, RoundTripKeepsEveryGrainBitForBitAndRefusesAnotherScene) {
  const auto ds = small_scene();
  SampleState s = capture_sample(ds.scene.system);
  s.key = ds.preparation_key;
  s.preparation_friction = 0.1;
  s.solid_fraction = 0.6;
  const auto dir = std::filesystem::temp_directory_path() / ("sable_sample_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "s.h5").string();
  write_sample(path, s);
  const SampleState r = read_sample(path, ds.preparation_key);
  ASSERT_EQ(r.position.size(), s.position.size());
  for (std::size_t i = 0; i < s.position.size(); ++i) {
    EXPECT_EQ(r.position[i], s.position[i]);
    EXPECT_EQ(r.radius[i], s.radius[i]);
    EXPECT_EQ(r.id[i], s.id[i]);
  }
  try {
    read_sample(path, "0123456789abcdef");
    FAIL() << "another scene's sample was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another scene"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "bad.h5") << "not hdf5";
  EXPECT_THROW(read_sample((dir / "bad.h5").string(), ds.preparation_key), InputError);
  EXPECT_THROW(read_sample((dir / "missing.h5").string(), ds.preparation_key), InputError);
  std::filesystem::remove_all(dir);
}

TEST(DirectShearScene, PreparationKeyIgnoresTheShearAndTheCacheFolderAndFollowsTheSample) {
  const auto a = small_scene();
  const auto b = small_scene({"direct_shear.shear.velocity=0.01"});
  const auto c = small_scene({"direct_shear.sample.seed=2"});
  const auto elsewhere = small_scene({"direct_shear.preparation.cache=/tmp/other"});
  EXPECT_EQ(a.preparation_key, b.preparation_key);
  EXPECT_EQ(a.preparation_key, elsewhere.preparation_key);  // where samples are kept is not what they are
  EXPECT_NE(a.preparation_key, c.preparation_key);
}

TEST(DirectShearScene, DryAndWetScenesOfOneProtocolShareTheirPreparedSample) {
  // Samples are prepared dry: the cohesion law, its parameters and the water do not shape them.
  const auto dry = small_scene();
  const auto wet = small_scene({}, kWetScene);
  const auto hertz = small_scene({"laws.normal=hertz"});
  EXPECT_EQ(dry.preparation_key, wet.preparation_key);
  EXPECT_NE(dry.preparation_key, hertz.preparation_key);  // the contact law does
}

TEST(DirectShearScene, TargetNoneMeansOnePreparationWithTheGivenFriction) {
  const auto ds = small_scene({"direct_shear.preparation.target_solid_fraction=none"});
  EXPECT_FALSE(ds.spec.preparation.target_solid_fraction.has_value());
  EXPECT_THROW(small_scene({"direct_shear.preparation.target_solid_fraction=nine"}), InputError);
}

TEST(DirectShearScene, ShearTimeStepMayBeFinerOrCoarserButNotAboveTheStableLimit) {
  EXPECT_DOUBLE_EQ(*small_scene({"direct_shear.shear.time_step=0.5e-6"}).spec.shear.time_step, 0.5e-6);
  EXPECT_DOUBLE_EQ(*small_scene({"direct_shear.shear.time_step=2e-6"}).spec.shear.time_step, 2e-6);
  EXPECT_THROW(small_scene({"direct_shear.shear.time_step=-1e-6"}), InputError);
  // Above the stable limit (CTC2 beads: 6.5e-6 s): refused before any preparation or output.
  const auto ds = small_scene({"direct_shear.shear.time_step=1e-4"});
  const auto dir = std::filesystem::temp_directory_path() / ("sable_shear_dt_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  DirectShearOptions opt;
  opt.out_dir = dir.string();
  opt.use_cache = false;
  try {
    run_direct_shear(ds, opt);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("direct_shear.shear.time_step"), std::string::npos) << m;
    EXPECT_NE(m.find("stable limit"), std::string::npos) << m;
    EXPECT_NE(m.find("allowed: (0, "), std::string::npos) << m;
  }
  EXPECT_FALSE(std::filesystem::exists(dir)) << "nothing written for a refused scene";
}

TEST(DirectShearScene, InertialNumberGivesTheShearVelocityVEqualsIBandSqrtSigmaOverRho) {
  // The shipped scene without its velocity, shrunk as small_scene does.
  std::ifstream in(kScene);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string with = "shear: {velocity: 0.02, ";
  ASSERT_NE(text.find(with), std::string::npos);
  text.replace(text.find(with), with.size(), "shear: {");
  auto load = [&](std::vector<std::string> sets) {
    sets.insert(sets.end(), {"direct_shear.sample.count=250", "direct_shear.box.diameter=0.025",
                             "direct_shear.box.height=0.06", "direct_shear.shear.displacement=0.6e-3"});
    return load_direct_shear_text(text, "casagrande.yaml", sets);
  };
  auto refusal = [&](const std::vector<std::string>& sets) {
    try {
      load(sets);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // I = 3e-4, 10 grain diameters, 120 kPa on glass (2546 kg/m³): V = 3e-3 √(120e3 / 2546).
  const auto ds = load({"direct_shear.shear.inertial_number=3e-4"});
  EXPECT_NEAR(ds.spec.shear.velocity, 3e-4 * 10.0 * std::sqrt(120e3 / 2546.0), 1e-12);
  EXPECT_DOUBLE_EQ(*ds.spec.shear.inertial_number, 3e-4);
  // At 1 kPa the same I shears √120 times slower.
  const auto low = load({"direct_shear.shear.inertial_number=3e-4", "direct_shear.normal_stress=1e3"});
  EXPECT_NEAR(ds.spec.shear.velocity / low.spec.shear.velocity, std::sqrt(120.0), 1e-9);
  EXPECT_NE(refusal({"direct_shear.shear.inertial_number=3e-4", "direct_shear.shear.velocity=0.05"})
                .find("give velocity or inertial_number, not both"),
            std::string::npos);
  const std::string fast = refusal({"direct_shear.shear.inertial_number=0.09", "direct_shear.normal_stress=1e9"});
  EXPECT_NE(fast.find("allowed (0, 10] m/s"), std::string::npos) << fast;
  EXPECT_NE(refusal({"direct_shear.shear.inertial_number=0.5"}).find("inertial_number"), std::string::npos);
}

TEST(DirectShearScene, ShearSkinReusesThePreparedSampleAndStaysBelowTheLargestGrain) {
  const auto base = small_scene();
  const auto fine = small_scene({"direct_shear.shear.skin=0.1e-3"});
  EXPECT_DOUBLE_EQ(*fine.spec.shear.skin, 0.1e-3);
  EXPECT_DOUBLE_EQ(*base.spec.shear.skin, 0.3e-3);  // the shipped scene's, as its preparation's
  EXPECT_EQ(base.preparation_key, fine.preparation_key);  // the skin axis of a study shears one sample
  for (const char* bad : {"direct_shear.shear.skin=0", "direct_shear.shear.skin=4e-3"}) {
    try {
      small_scene({bad});
      FAIL() << bad << " accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("skin"), std::string::npos) << m;
      EXPECT_NE(m.find("0.0031"), std::string::npos) << m;  // the largest diameter, the range's top
    }
  }
}

TEST(DirectShearScene, ShearLongerThanTheRingThicknessIsRefused) {
  try {
    small_scene({"direct_shear.shear.displacement=0.02"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("casagrande.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("displacement"), std::string::npos) << m;
    EXPECT_NE(m.find("ring_thickness"), std::string::npos) << m;
  }
}

// Columns of a series.csv by name (header "name [unit]").
std::map<std::string, std::vector<double>> read_series(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) names.push_back(h.substr(0, h.find(" [")));
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::size_t k = 0;
    for (std::string v; std::getline(ls, v, ',') && k < names.size(); ++k) cols[names[k]].push_back(std::stod(v));
  }
  return cols;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// A few hundred grains through the whole protocol. A frictional packing sheared under σ resists
// with τ/σ of the order of the friction: between 0.15 and 1; the lid carries σ; the two halves
// measure the same mean T (action and reaction through the sample); the test is quasi-static.
TEST(DirectShearSmoke, FewHundredGrainsShearPlausiblyAndACachedRerunGivesTheSameBits) {
  const auto ds = small_scene();
  const auto dir = std::filesystem::temp_directory_path() / ("sable_shear_smoke_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  auto ds_cached = ds;
  ds_cached.spec.preparation.cache_dir = (dir / "samples").string();
  DirectShearOptions opt;
  opt.out_dir = (dir / "run").string();
  const auto s = run_direct_shear(ds_cached, opt);
  const double sigma = ds.spec.normal_stress;
  EXPECT_GT(s.peak_shear_stress / sigma, 0.15);
  EXPECT_LT(s.peak_shear_stress / sigma, 1.0);
  EXPECT_GT(s.solid_fraction, 0.50);
  EXPECT_LT(s.solid_fraction, 0.64);
  EXPECT_LT(std::abs(s.final_height_change), 1e-3);

  auto c = read_series((dir / "run" / "series.csv").string());
  ASSERT_GT(c["shear_stress"].size(), 10u);
  EXPECT_NEAR(mean(c["lid_stress"]) / sigma, 1.0, 0.05);
  EXPECT_NEAR(mean(c["shear_force_lower"]) / mean(c["shear_force_upper"]), 1.0, 0.1);
  EXPECT_LT(c["inertial_number"].back(), 1e-3);
  EXPECT_NEAR(c["shear_displacement"].back(), 0.6e-3, 1e-9);
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "preparation.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "summary.json"));

  // The same scene again starts from the cached sample and gives the same bits.
  DirectShearOptions again = opt;
  again.out_dir = (dir / "again").string();
  EXPECT_TRUE(prepare_sample(ds_cached, again).from_cache);
  const auto s2 = run_direct_shear(ds_cached, again);
  EXPECT_EQ(s2.peak_shear_stress, s.peak_shear_stress);
  EXPECT_EQ(s2.final_height_change, s.final_height_change);
  EXPECT_EQ(s2.solid_fraction, s.solid_fraction);
  std::filesystem::remove_all(dir);
}

// Held at its height, the lid does not move through the shear (Δh = 0 to the bit) and the normal
// stress the sample bears is measured instead of imposed: it moves away from σ as the sample
// dilates against the lid or contracts.
TEST(DirectShearSmoke, ConstantVolumeHoldsTheLidAndMeasuresTheNormalStress) {
  const auto ds = small_scene({"direct_shear.shear.constant_volume=true"});
  EXPECT_TRUE(ds.spec.shear.constant_volume);
  const auto dir = std::filesystem::temp_directory_path() / ("sable_shear_cv_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  DirectShearOptions opt;
  opt.out_dir = dir.string();
  opt.use_cache = false;
  const auto s = run_direct_shear(ds, opt);
  EXPECT_EQ(s.final_height_change, 0.0);
  auto c = read_series((dir / "series.csv").string());
  ASSERT_GT(c["lid_stress"].size(), 10u);
  for (const double dh : c["height_change"]) EXPECT_EQ(dh, 0.0);
  const auto [lo, hi] = std::minmax_element(c["lid_stress"].begin() + 1, c["lid_stress"].end());
  EXPECT_GT(*hi - *lo, 0.01 * ds.spec.normal_stress) << "the measured normal stress follows the shear";
  EXPECT_GT(s.peak_shear_stress, 0.0);
  std::filesystem::remove_all(dir);
}

// The wet scene shrunk the same way, with water scaled to its ~500 contacts: bridges carry the
// water, hold about F(0) of Soulié's law, and the total stays what was put in.
TEST(DirectShearSmoke, WetSampleKeepsItsWaterInBridgesAndOnGrains) {
  auto ds = small_scene({"direct_shear.wetting.water=1.5e-7"}, kWetScene);
  const auto dir = std::filesystem::temp_directory_path() / ("sable_shear_wet_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  DirectShearOptions opt;
  opt.out_dir = dir.string();
  opt.use_cache = false;
  run_direct_shear(ds, opt);
  auto c = read_series((dir / "series.csv").string());
  ASSERT_GT(c["water_total"].size(), 10u);
  for (double w : c["water_total"]) EXPECT_NEAR(w, 1.5e-7, 1e-12 * 1.5e-7);
  EXPECT_GT(c["bridges"].front(), 100.0);
  EXPECT_GT(c["water_in_bridges"].back(), 0.5 * 1.5e-7);
  // F(0) for V ≈ 3e-10 m³ between 1.5 mm beads is ≈ 0.6 mN (physics.md); the largest of ~500.
  EXPECT_GT(c["max_cohesion_force"].front(), 3e-4);
  EXPECT_LT(c["max_cohesion_force"].front(), 1.5e-3);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sable
