#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "core/config/config.hpp"

using namespace artslam;

namespace {

const std::string kConfigs = std::string(ARTSLAM_SOURCE_DIR) + "/configs/";

// Moves every field to another valid value, so loading a file over the result shows which keys
// the file really sets. Uses the same field lists as the library.
struct Perturb {
  std::size_t changed = 0;

  void operator()(std::string_view, bool& value, std::string_view) {
    value = !value;
    ++changed;
  }
  void operator()(std::string_view key, int& value, std::string_view, Limits limits) {
    int next = value / 2;
    if (next == value || !limits.contains(next)) next = value + 1;
    EXPECT_TRUE(limits.contains(next)) << key;
    value = next;
    ++changed;
  }
  void operator()(std::string_view key, double& value, std::string_view, Limits limits) {
    // Halving keeps every ordering between fields (min < max, fine < coarse), so the result is valid.
    double next = value * 0.5;
    if (next == value || !limits.contains(next)) next = value + 1.0;
    EXPECT_TRUE(limits.contains(next)) << key;
    value = next;
    ++changed;
  }
  template <NamedEnum E>
  void operator()(std::string_view, E& value, std::string_view) {
    value = static_cast<E>((static_cast<std::size_t>(value) + 1) % names_of<E>().size());
    ++changed;
  }
  template <class S>
  void section(std::string_view, S& sub, std::string_view) {
    sub.visit(*this);
  }
};

SlamConfig perturbed_config() {
  SlamConfig config;
  Perturb perturb;
  config.visit(perturb);
  EXPECT_EQ(perturb.changed, config_keys().size());
  return config;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "artslam_config_" + name;
  std::ofstream(path) << text;
  return path;
}

// Applies `text` as "user.yaml", expecting a ConfigError for `key` whose message has `fragment`.
ConfigError expect_error(const std::string& text, const std::string& key, const std::string& fragment) {
  SlamConfig config;
  try {
    apply_yaml(config, text, "user.yaml");
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.source(), "user.yaml");
    EXPECT_EQ(e.key(), key) << what;
    EXPECT_NE(what.find("user.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    return e;
  }
  ADD_FAILURE() << "no ConfigError for:\n" << text;
  return ConfigError("", "", "");
}

}  // namespace

TEST(Config, DefaultYamlSetsEveryKeyToTheStructDefault) {
  SlamConfig loaded;
  auto keys = apply_yaml_file(loaded, kConfigs + "default.yaml");
  auto expected = config_keys();
  std::sort(keys.begin(), keys.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(keys, expected);  // no key missing from default.yaml, none extra
  EXPECT_EQ(to_json(loaded), to_json(SlamConfig{}));
}

TEST(Config, DefaultYamlOverwritesEveryPerturbedField) {
  SlamConfig config = perturbed_config();
  ASSERT_NE(to_json(config), to_json(SlamConfig{}));
  apply_yaml_file(config, kConfigs + "default.yaml");
  EXPECT_EQ(to_yaml(config), to_yaml(SlamConfig{}));
}

TEST(Config, DefaultsAreValidAndFollowTableOne) {
  const SlamConfig c;
  EXPECT_NO_THROW(validate(c));
  EXPECT_NO_THROW(validate(perturbed_config()));
  EXPECT_EQ(c.prefilter.downsample_method, DownsampleMethod::kVoxelGrid);
  EXPECT_DOUBLE_EQ(c.prefilter.downsample_resolution, 0.25);
  EXPECT_EQ(c.prefilter.outlier_removal_method, OutlierRemovalMethod::kRadius);
  EXPECT_DOUBLE_EQ(c.prefilter.radius_search, 0.4);
  EXPECT_DOUBLE_EQ(c.tracker.keyframe_delta_trans, 5.0);
  EXPECT_DOUBLE_EQ(c.tracker.keyframe_delta_angle, 0.25);
  EXPECT_DOUBLE_EQ(c.tracker.keyframe_delta_time, 1.0);
  EXPECT_DOUBLE_EQ(c.loop.search_radius, 40.0);
  EXPECT_DOUBLE_EQ(c.loop.min_accum_distance, 25.0);
  EXPECT_EQ(c.registration.method, RegistrationMethod::kGicp);
  EXPECT_EQ(c.registration.max_iterations, 64);
  EXPECT_DOUBLE_EQ(c.registration.transformation_epsilon, 0.1);
  EXPECT_LE(c.registration.ndt_transformation_epsilon, 1e-4);
}

TEST(Config, PartialOverlayChangesOnlyTheNamedKeys) {
  SlamConfig config;
  const auto keys = apply_yaml(config, "registration:\n  max_iterations: 10\nloop:\n  scan_context:\n    rings: 30\n",
                               "overlay.yaml");
  EXPECT_EQ(keys, (std::vector<std::string>{"registration.max_iterations", "loop.scan_context.rings"}));
  SlamConfig expected;
  expected.registration.max_iterations = 10;
  expected.loop.scan_context.rings = 30;
  EXPECT_EQ(to_json(config), to_json(expected));
}

TEST(Config, EmptyFilesAndSectionsChangeNothing) {
  SlamConfig config;
  EXPECT_TRUE(apply_yaml(config, "", "empty.yaml").empty());
  EXPECT_TRUE(apply_yaml(config, "# only a comment\n", "comment.yaml").empty());
  EXPECT_TRUE(apply_yaml(config, "prefilter:\n  # max_range: 50\n", "null_section.yaml").empty());
  EXPECT_EQ(to_json(config), to_json(SlamConfig{}));
}

TEST(Config, LayersApplyInOrder) {
  const auto a = write_temp("a.yaml", "registration:\n  max_iterations: 10\n  threads: 4\n");
  const auto b = write_temp("b.yaml", "registration:\n  max_iterations: 20\n");
  const auto ab = load_config_layers({kConfigs + "default.yaml", a, b});
  EXPECT_EQ(ab.registration.max_iterations, 20);
  EXPECT_EQ(ab.registration.threads, 4);
  const auto ba = load_config_layers({kConfigs + "default.yaml", b, a});
  EXPECT_EQ(ba.registration.max_iterations, 10);
  EXPECT_EQ(load_config(a).registration.max_iterations, 10);
}

TEST(Config, CrossFieldRulesAreCheckedOnTheFinalLayer) {
  // max_range 0.5 alone breaks min_range < max_range; a later layer lowering min_range fixes it.
  const auto narrow = write_temp("narrow.yaml", "prefilter:\n  max_range: 0.5\n");
  const auto near = write_temp("near.yaml", "prefilter:\n  min_range: 0.1\n");
  EXPECT_DOUBLE_EQ(load_config_layers({narrow, near}).prefilter.max_range, 0.5);
  try {
    load_config_layers({kConfigs + "default.yaml", narrow});
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.source(), narrow);  // the layer that broke the rule, not default.yaml
    EXPECT_EQ(e.key(), "prefilter.max_range");
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(what.find("must be less than prefilter.max_range"), std::string::npos) << what;
  }
  expect_error("pretracker:\n  fine_resolution: 2.0\n", "pretracker.fine_resolution", "must be less than");
  expect_error("pretracker:\n  startup_resolution: 0.5\n", "pretracker.startup_resolution", "more than");
  expect_error("prefilter:\n  radius_search: 0.2\n", "prefilter.radius_search", "downsample_resolution");
  expect_error("floor:\n  ransac_distance: 2.0\n", "floor.ransac_distance", "height_clip_range");
}

TEST(Config, UnknownKeyNamesFileFullKeyAndSuggestion) {
  const auto e = expect_error("registration:\n  max_iteration: 5\n", "registration.max_iteration", "unknown key");
  EXPECT_NE(std::string(e.what()).find("did you mean 'registration.max_iterations'"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), 2);
  expect_error("registraton:\n  max_iterations: 5\n", "registraton", "did you mean 'registration'");
  expect_error("max_range: 5\n", "max_range", "prefilter.max_range");
  expect_error("run:\n  zzz: 1\n", "run.zzz", "keys of 'run': threaded");
}

TEST(Config, WrongTypeIsReported) {
  expect_error("registration:\n  max_iterations: abc\n", "registration.max_iterations",
               "expected an integer, got 'abc'");
  expect_error("registration:\n  max_iterations: 2.5\n", "registration.max_iterations", "expected an integer");
  expect_error("prefilter:\n  max_range: abc\n", "prefilter.max_range", "expected a number, got 'abc'");
  expect_error("prefilter:\n  max_range: [1, 2]\n", "prefilter.max_range", "expected a number, got a sequence");
  expect_error("prefilter:\n  max_range: \"50\"\n", "prefilter.max_range", "quoted string");
  expect_error("prefilter:\n  max_range:\n", "prefilter.max_range", "got nothing");
  expect_error("run:\n  threaded: maybe\n", "run.threaded", "expected true or false, got 'maybe'");
  expect_error("registration:\n  method: [gicp]\n", "registration.method", "got a sequence");
}

TEST(Config, OutOfRangeStatesTheRange) {
  expect_error("prefilter:\n  downsample_resolution: -1\n", "prefilter.downsample_resolution",
               "out of range: got -1.0, must be > 0");
  expect_error("registration:\n  ndt_transformation_epsilon: 0.1\n", "registration.ndt_transformation_epsilon",
               "must be in (0, 0.0001]");
  expect_error("prefilter:\n  parallel_parts: 0\n", "prefilter.parallel_parts", "must be in [1, 64]");
  expect_error("registration:\n  max_iterations: 99999999999\n", "registration.max_iterations", "out of range");
  expect_error("prefilter:\n  max_range: .nan\n", "prefilter.max_range", "expected a number");
  expect_error("prefilter:\n  max_range: inf\n", "prefilter.max_range", "finite");
  expect_error("prefilter:\n  max_range: 1e999\n", "prefilter.max_range", "out of range: got 1e999");
}

TEST(Config, UnknownEnumValueListsTheAllowedOnes) {
  expect_error("registration:\n  method: fast_vgicp\n", "registration.method",
               "unknown value 'fast_vgicp' (allowed: gicp, vgicp, icp, ndt, pcl_gicp, pcl_icp, pcl_ndt)");
  SlamConfig config;
  apply_yaml(config, "prefilter:\n  downsample_method: APPROX_VOXELGRID\n", "paper_spelling.yaml");
  EXPECT_EQ(config.prefilter.downsample_method, DownsampleMethod::kApproxVoxelGrid);
  EXPECT_EQ(to_string(RegistrationMethod::kPclNdt), "pcl_ndt");
  EXPECT_EQ(parse_enum<TrackerGuess>("constant_motion"), TrackerGuess::kConstantMotion);
  try {
    parse_enum<RobustKernel>("tukey");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("allowed: none, huber, cauchy"), std::string::npos) << e.what();
  }
}

TEST(Config, YamlSyntaxErrorHasLineAndColumn) {
  const auto e = expect_error("registration:\n  max_iterations: [1, 2\nloop:\n  enabled: true\n", "",
                              "YAML syntax error");
  EXPECT_GT(e.line(), 0);
  EXPECT_GT(e.column(), 0);
  EXPECT_NE(std::string(e.what()).find("after key 'registration.max_iterations'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("user.yaml:" + std::to_string(e.line()) + ":"), std::string::npos);
}

TEST(Config, NonMappingSectionAndDocumentAreRejected) {
  expect_error("prefilter: 5\n", "prefilter", "expected a mapping (a section of keys), got '5'");
  expect_error("loop:\n  scan_context: [1, 2]\n", "loop.scan_context", "expected a mapping");
  expect_error("- prefilter\n- loop\n", "", "expected a mapping of sections at the top level");
  expect_error("run:\n  threaded: true\n  threaded: false\n", "run.threaded", "duplicate key");
  expect_error("run:\n  threaded: true\n---\nrun:\n  threaded: false\n", "", "expected one YAML document");
  // yaml-cpp's LoadAll loops forever on a leading ',' (found by tests/fuzz/fuzz_config); Load refuses it.
  expect_error(", a\n", "", "");
  expect_error(",\n", "", "");
}

TEST(Config, FailedApplyLeavesTheConfigUnchanged) {
  SlamConfig config;
  EXPECT_THROW(apply_yaml(config, "map:\n  voxel_resolution: 0.5\n  octomap_resolution: -1\n", "bad.yaml"),
               ConfigError);
  EXPECT_EQ(to_json(config), to_json(SlamConfig{}));
}

TEST(Config, ValidateChecksConfigsBuiltInCode) {
  SlamConfig config;
  config.registration.max_iterations = 0;
  try {
    validate(config, "cli");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "registration.max_iterations");
    EXPECT_NE(std::string(e.what()).find("cli: registration.max_iterations: out of range"), std::string::npos)
        << e.what();
  }
}

TEST(Config, MissingFileIsAConfigError) {
  const std::string path = testing::TempDir() + "artslam_config_does_not_exist.yaml";
  try {
    load_config(path);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), path);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

TEST(Config, ToYamlRoundTripsExactly) {
  const SlamConfig original = perturbed_config();
  SlamConfig reloaded;
  const auto keys = apply_yaml(reloaded, to_yaml(original), "roundtrip.yaml");
  EXPECT_EQ(keys.size(), config_keys().size());
  EXPECT_EQ(to_json(reloaded), to_json(original));
  EXPECT_EQ(to_yaml(reloaded), to_yaml(original));
  // Doubles print with a '.', so YAML 1.1 readers (PyYAML) see floats too.
  EXPECT_NE(to_yaml(SlamConfig{}).find("pcl_transformation_epsilon: 1.0e-08"), std::string::npos);
}

TEST(Config, ToJsonRecordsEveryValue) {
  SlamConfig config;
  config.registration.method = RegistrationMethod::kVgicp;
  const std::string json = to_json(config);
  EXPECT_NE(json.find("\"method\": \"vgicp\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"scan_context\": {"), std::string::npos) << json;
  EXPECT_NE(json.find("\"threaded\": true"), std::string::npos) << json;
  for (const auto& key : config_keys()) {
    const std::string leaf = key.substr(key.rfind('.') + 1);
    EXPECT_NE(json.find("\"" + leaf + "\":"), std::string::npos) << key;
  }
}

TEST(Config, ShippedOverlaysLoadCleanly) {
  const auto kitti = load_config_layers({kConfigs + "default.yaml", kConfigs + "kitti.yaml"});
  EXPECT_DOUBLE_EQ(kitti.prefilter.max_range, 80.0);
  EXPECT_DOUBLE_EQ(kitti.floor.sensor_height, 1.73);
  EXPECT_DOUBLE_EQ(kitti.tracker.keyframe_delta_time, 1.0);
  const auto sim = load_config_layers({kConfigs + "default.yaml", kConfigs + "sim.yaml"});
  EXPECT_FALSE(sim.run.threaded);
  EXPECT_NO_THROW(load_config(kConfigs + "kitti.yaml"));
  EXPECT_NO_THROW(load_config(kConfigs + "sim.yaml"));
}

TEST(Config, KeysAreUniqueAndDotted) {
  const auto keys = config_keys();
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()).size(), keys.size());
  EXPECT_EQ(keys.front(), "prefilter.min_range");
  EXPECT_NE(std::find(keys.begin(), keys.end(), "loop.scan_context.distance_threshold"), keys.end());
}
