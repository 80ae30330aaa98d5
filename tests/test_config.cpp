// Unit tests of the YAML configuration: printing, loading, error messages and range checks.
#include <gtest/gtest.h>

#include <unistd.h>
#include "test_support.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"
#include "msstereo/types.hpp"

namespace fs = std::filesystem;
using msstereo::Config;
using msstereo::configToYaml;
using msstereo::InputError;
using msstereo::loadConfig;
using msstereo::validateConfig;

namespace {

// Every field of the Config, compared one by one.
void expectSameConfig(const Config& a, const Config& b) {
  EXPECT_EQ(a.max_disparity, b.max_disparity);
  EXPECT_EQ(a.backend, b.backend);
  EXPECT_EQ(a.threads, b.threads);
  EXPECT_EQ(a.sky.enabled, b.sky.enabled);
  EXPECT_EQ(a.sky.downscale, b.sky.downscale);
  EXPECT_DOUBLE_EQ(a.sky.blur_sigma, b.sky.blur_sigma);
  EXPECT_EQ(a.sky.blue_hue_min, b.sky.blue_hue_min);
  EXPECT_EQ(a.sky.blue_hue_max, b.sky.blue_hue_max);
  EXPECT_EQ(a.sky.blue_saturation_max, b.sky.blue_saturation_max);
  EXPECT_EQ(a.sky.grey_saturation_max, b.sky.grey_saturation_max);
  EXPECT_EQ(a.sky.value_min, b.sky.value_min);
  EXPECT_DOUBLE_EQ(a.sky.never_sky_below, b.sky.never_sky_below);
  EXPECT_EQ(a.sky.texture_max, b.sky.texture_max);
  EXPECT_DOUBLE_EQ(a.sky.blue_nir_ratio_max, b.sky.blue_nir_ratio_max);
  EXPECT_EQ(a.sky.find_gray_card, b.sky.find_gray_card);
  EXPECT_DOUBLE_EQ(a.sky.matched_share_max, b.sky.matched_share_max);
  EXPECT_EQ(a.sky.matched_min_disparity, b.sky.matched_min_disparity);
  EXPECT_EQ(a.sky.connected_to_top, b.sky.connected_to_top);
  EXPECT_EQ(a.sky.edge_max, b.sky.edge_max);
  EXPECT_DOUBLE_EQ(a.enhance.clahe_clip, b.enhance.clahe_clip);
  EXPECT_EQ(a.enhance.clahe_tiles, b.enhance.clahe_tiles);
  EXPECT_EQ(a.enhance.median_kernel, b.enhance.median_kernel);
  EXPECT_EQ(a.descriptor.local_radius, b.descriptor.local_radius);
  EXPECT_DOUBLE_EQ(a.descriptor.local_sigma, b.descriptor.local_sigma);
  EXPECT_EQ(a.descriptor.area_radius, b.descriptor.area_radius);
  EXPECT_DOUBLE_EQ(a.descriptor.area_sigma, b.descriptor.area_sigma);
  EXPECT_DOUBLE_EQ(a.descriptor.local_weight, b.descriptor.local_weight);
  EXPECT_EQ(a.aggregation.method, b.aggregation.method);
  EXPECT_EQ(a.aggregation.box_radius, b.aggregation.box_radius);
  EXPECT_EQ(a.aggregation.sgm_p1, b.aggregation.sgm_p1);
  EXPECT_EQ(a.aggregation.sgm_p2, b.aggregation.sgm_p2);
  EXPECT_EQ(a.segmentation.downsample, b.segmentation.downsample);
  EXPECT_DOUBLE_EQ(a.segmentation.spatial_radius, b.segmentation.spatial_radius);
  EXPECT_DOUBLE_EQ(a.segmentation.color_radius, b.segmentation.color_radius);
  EXPECT_DOUBLE_EQ(a.segmentation.merge_color_distance, b.segmentation.merge_color_distance);
  EXPECT_EQ(a.segmentation.min_region_pixels, b.segmentation.min_region_pixels);
  EXPECT_EQ(a.exclusion.gray_card_rows, b.exclusion.gray_card_rows);
  EXPECT_EQ(a.exclusion.no_overlap_columns, b.exclusion.no_overlap_columns);
  EXPECT_DOUBLE_EQ(a.superpixel.minima_tolerance, b.superpixel.minima_tolerance);
  EXPECT_EQ(a.superpixel.max_minima_per_pixel, b.superpixel.max_minima_per_pixel);
  EXPECT_DOUBLE_EQ(a.superpixel.cost_tolerance, b.superpixel.cost_tolerance);
  EXPECT_EQ(a.superpixel.histogram_bins, b.superpixel.histogram_bins);
  EXPECT_DOUBLE_EQ(a.superpixel.min_support, b.superpixel.min_support);
  EXPECT_EQ(a.refine_vote.iterations, b.refine_vote.iterations);
  EXPECT_DOUBLE_EQ(a.refine_vote.hue_tolerance, b.refine_vote.hue_tolerance);
  EXPECT_DOUBLE_EQ(a.refine_vote.variance_ratio, b.refine_vote.variance_ratio);
  EXPECT_DOUBLE_EQ(a.refine_vote.color_tolerance, b.refine_vote.color_tolerance);
  EXPECT_DOUBLE_EQ(a.refine_vote.disparity_tolerance, b.refine_vote.disparity_tolerance);
  EXPECT_DOUBLE_EQ(a.refine_vote.min_agreement, b.refine_vote.min_agreement);
  EXPECT_EQ(a.refine_cluster.enabled, b.refine_cluster.enabled);
  EXPECT_DOUBLE_EQ(a.refine_cluster.gradient_threshold, b.refine_cluster.gradient_threshold);
  EXPECT_DOUBLE_EQ(a.refine_cluster.max_cluster_fraction, b.refine_cluster.max_cluster_fraction);
  EXPECT_EQ(a.refine_cluster.keep_confident_thin, b.refine_cluster.keep_confident_thin);
  EXPECT_DOUBLE_EQ(a.refine_cluster.confident_cost, b.refine_cluster.confident_cost);
  EXPECT_EQ(a.subpixel.search_radius, b.subpixel.search_radius);
  EXPECT_DOUBLE_EQ(a.ndvi.threshold, b.ndvi.threshold);
  EXPECT_DOUBLE_EQ(a.ndvi.min_signal, b.ndvi.min_signal);
}

// A fresh folder per test.
class ConfigTest : public msstereo::test::TempDirTest {
 protected:
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }

  // The InputError message of loading `text`, or "" when it loads.
  std::string loadError(const std::string& text, std::string* path_out = nullptr) const {
    const std::string p = write("bad.yaml", text);
    if (path_out) *path_out = p;
    try {
      loadConfig(p);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

std::string validateError(const Config& c) {
  try {
    validateConfig(c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

using ConfigYaml = ConfigTest;
using ConfigErrors = ConfigTest;

TEST_F(ConfigYaml, DefaultsRoundTrip) {
  const Config defaults;
  const std::string yaml = configToYaml(defaults);
  EXPECT_TRUE(contains(yaml, "max_disparity: 100"));
  EXPECT_TRUE(contains(yaml, "local_weight: 0.4"));
  EXPECT_TRUE(contains(yaml, "method: sgm"));
  const Config loaded = loadConfig(write("defaults.yaml", yaml));
  expectSameConfig(loaded, defaults);
}

TEST_F(ConfigYaml, NonDefaultValuesRoundTrip) {
  Config c;
  c.max_disparity = 64;
  c.threads = 3;
  c.sky.enabled = false;
  c.sky.downscale = 2;
  c.sky.blur_sigma = 0.75;
  c.sky.blue_hue_min = 80;
  c.sky.blue_hue_max = 140;
  c.sky.blue_saturation_max = 160;
  c.sky.grey_saturation_max = 30;
  c.sky.value_min = 120;
  c.sky.never_sky_below = 0.6;
  c.sky.connected_to_top = false;
  c.sky.edge_max = 17;
  c.enhance.clahe_clip = 3.5;
  c.enhance.clahe_tiles = 4;
  c.enhance.median_kernel = 3;
  c.descriptor.local_radius = 3;
  c.descriptor.local_sigma = 1.25;
  c.descriptor.area_radius = 9;
  c.descriptor.area_sigma = 4.125;
  c.descriptor.local_weight = 0.7;
  c.aggregation.method = msstereo::AggregationMethod::kBox;
  c.aggregation.box_radius = 3;
  c.aggregation.sgm_p1 = 12;
  c.aggregation.sgm_p2 = 120;
  c.segmentation.downsample = 3;
  c.segmentation.spatial_radius = 6.5;
  c.segmentation.color_radius = 12.0;
  c.segmentation.merge_color_distance = 7.0;
  c.segmentation.min_region_pixels = 9;
  c.exclusion.gray_card_rows = 40;
  c.exclusion.no_overlap_columns = 0;
  c.superpixel.minima_tolerance = 0.05;
  c.superpixel.max_minima_per_pixel = 2;
  c.superpixel.cost_tolerance = 0.2;
  c.superpixel.histogram_bins = 32;
  c.superpixel.min_support = 0.3;
  c.refine_vote.iterations = 5;
  c.refine_vote.hue_tolerance = 20.0;
  c.refine_vote.variance_ratio = 2.5;
  c.refine_vote.color_tolerance = 30.0;
  c.refine_vote.disparity_tolerance = 0.75;
  c.refine_vote.min_agreement = 0.6;
  c.refine_cluster.enabled = false;
  c.refine_cluster.gradient_threshold = 2.0;
  c.refine_cluster.max_cluster_fraction = 1e-5;  // printed in exponent form
  c.refine_cluster.keep_confident_thin = false;
  c.refine_cluster.confident_cost = 0.125;
  c.subpixel.search_radius = 1;
  c.ndvi.threshold = -0.1;
  c.ndvi.min_signal = 0.0;
  const Config loaded = loadConfig(write("custom.yaml", configToYaml(c)));
  expectSameConfig(loaded, c);
}

TEST_F(ConfigYaml, EveryDocumentedKeyLoadsByItsName) {
  // Written by hand from config.hpp / README, so renaming a key (even consistently in the
  // printer and the loader) breaks this test: the key names are the file format.
  const Config c = loadConfig(write("all.yaml",
                                    "max_disparity: 90\n"
                                    "backend: cpu\n"
                                    "threads: 2\n"
                                    "sky:\n"
                                    "  enabled: false\n"
                                    "  downscale: 3\n"
                                    "  blur_sigma: 2.5\n"
                                    "  blue_hue_min: 80\n"
                                    "  blue_hue_max: 130\n"
                                    "  blue_saturation_max: 150\n"
                                    "  grey_saturation_max: 30\n"
                                    "  value_min: 120\n"
                                    "  never_sky_below: 0.5\n"
                                    "  connected_to_top: false\n"
                                    "  texture_max: 12\n"
                                    "  blue_nir_ratio_max: 0.6\n"
                                    "  find_gray_card: false\n"
                                    "  matched_share_max: 0.5\n"
                                    "  matched_min_disparity: 3\n"
                                    "enhance:\n"
                                    "  clahe_clip: 3.0\n"
                                    "  clahe_tiles: 6\n"
                                    "  median_kernel: 5\n"
                                    "descriptor:\n"
                                    "  local_radius: 3\n"
                                    "  local_sigma: 1.5\n"
                                    "  area_radius: 8\n"
                                    "  area_sigma: 4.0\n"
                                    "  local_weight: 0.6\n"
                                    "aggregation:\n"
                                    "  method: none\n"
                                    "  box_radius: 1\n"
                                    "  sgm_p1: 20\n"
                                    "  sgm_p2: 200\n"
                                    "segmentation:\n"
                                    "  downsample: 4\n"
                                    "  spatial_radius: 7.0\n"
                                    "  color_radius: 9.0\n"
                                    "  merge_color_distance: 6.0\n"
                                    "  min_region_pixels: 10\n"
                                    "exclusion:\n"
                                    "  gray_card_rows: 12\n"
                                    "  no_overlap_columns: 30\n"
                                    "superpixel:\n"
                                    "  minima_tolerance: 0.1\n"
                                    "  max_minima_per_pixel: 4\n"
                                    "  cost_tolerance: 0.15\n"
                                    "  histogram_bins: 8\n"
                                    "  min_support: 0.25\n"
                                    "refine_vote:\n"
                                    "  iterations: 3\n"
                                    "  hue_tolerance: 15.0\n"
                                    "  variance_ratio: 4.0\n"
                                    "  color_tolerance: 20.0\n"
                                    "  disparity_tolerance: 2.0\n"
                                    "  min_agreement: 0.4\n"
                                    "refine_cluster:\n"
                                    "  enabled: false\n"
                                    "  gradient_threshold: 4.0\n"
                                    "  max_cluster_fraction: 0.01\n"
                                    "  keep_confident_thin: false\n"
                                    "  confident_cost: 0.3\n"
                                    "subpixel:\n"
                                    "  search_radius: 3\n"
                                    "ndvi:\n"
                                    "  threshold: 0.35\n"
                                    "  min_signal: 0.05\n"));
  Config e;
  e.max_disparity = 90;
  e.threads = 2;
  e.sky.enabled = false;
  e.sky.downscale = 3;
  e.sky.blur_sigma = 2.5;
  e.sky.blue_hue_min = 80;
  e.sky.blue_hue_max = 130;
  e.sky.blue_saturation_max = 150;
  e.sky.grey_saturation_max = 30;
  e.sky.value_min = 120;
  e.sky.never_sky_below = 0.5;
  e.sky.connected_to_top = false;
  e.sky.texture_max = 12;
  e.sky.blue_nir_ratio_max = 0.6;
  e.sky.find_gray_card = false;
  e.sky.matched_share_max = 0.5;
  e.sky.matched_min_disparity = 3;
  e.enhance.clahe_clip = 3.0;
  e.enhance.clahe_tiles = 6;
  e.enhance.median_kernel = 5;
  e.descriptor.local_radius = 3;
  e.descriptor.local_sigma = 1.5;
  e.descriptor.area_radius = 8;
  e.descriptor.area_sigma = 4.0;
  e.descriptor.local_weight = 0.6;
  e.aggregation.method = msstereo::AggregationMethod::kNone;
  e.aggregation.box_radius = 1;
  e.aggregation.sgm_p1 = 20;
  e.aggregation.sgm_p2 = 200;
  e.segmentation.downsample = 4;
  e.segmentation.spatial_radius = 7.0;
  e.segmentation.color_radius = 9.0;
  e.segmentation.merge_color_distance = 6.0;
  e.segmentation.min_region_pixels = 10;
  e.exclusion.gray_card_rows = 12;
  e.exclusion.no_overlap_columns = 30;
  e.superpixel.minima_tolerance = 0.1;
  e.superpixel.max_minima_per_pixel = 4;
  e.superpixel.cost_tolerance = 0.15;
  e.superpixel.histogram_bins = 8;
  e.superpixel.min_support = 0.25;
  e.refine_vote.iterations = 3;
  e.refine_vote.hue_tolerance = 15.0;
  e.refine_vote.variance_ratio = 4.0;
  e.refine_vote.color_tolerance = 20.0;
  e.refine_vote.disparity_tolerance = 2.0;
  e.refine_vote.min_agreement = 0.4;
  e.refine_cluster.enabled = false;
  e.refine_cluster.gradient_threshold = 4.0;
  e.refine_cluster.max_cluster_fraction = 0.01;
  e.refine_cluster.keep_confident_thin = false;
  e.refine_cluster.confident_cost = 0.3;
  e.subpixel.search_radius = 3;
  e.ndvi.threshold = 0.35;
  e.ndvi.min_signal = 0.05;
  expectSameConfig(c, e);
}

TEST_F(ConfigYaml, PartialFileChangesOnlyItsKeys) {
  const Config loaded = loadConfig(write("partial.yaml",
                                         "max_disparity: 64\n"
                                         "descriptor:\n"
                                         "  local_weight: 0.7\n"
                                         "aggregation:\n"
                                         "  method: box\n"
                                         "sky:\n"
                                         "  enabled: false\n"));
  Config expected;
  expected.max_disparity = 64;
  expected.descriptor.local_weight = 0.7;
  expected.aggregation.method = msstereo::AggregationMethod::kBox;
  expected.sky.enabled = false;
  expectSameConfig(loaded, expected);
}

TEST_F(ConfigYaml, EmptyFileGivesDefaults) {
  expectSameConfig(loadConfig(write("empty.yaml", "")), Config{});
  expectSameConfig(loadConfig(write("comments.yaml", "# nothing set\n")), Config{});
  // An empty section is allowed too.
  expectSameConfig(loadConfig(write("section.yaml", "sky:\n")), Config{});
}

TEST_F(ConfigErrors, MissingFileNamesTheFile) {
  const std::string missing = (dir_ / "does-not-exist.yaml").string();
  try {
    loadConfig(missing);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), missing)) << e.what();
  }
}

TEST_F(ConfigErrors, UnknownTopLevelKey) {
  std::string path;
  const std::string msg = loadError("max_disparity: 50\nmax_disparty: 60\n", &path);
  ASSERT_FALSE(msg.empty());
  EXPECT_TRUE(contains(msg, "max_disparty")) << msg;
  EXPECT_TRUE(contains(msg, path)) << msg;
  // A nested key at the top level is unknown there.
  const std::string msg2 = loadError("enabled: false\n");
  EXPECT_TRUE(contains(msg2, "'enabled'")) << msg2;
}

TEST_F(ConfigErrors, UnknownNestedKey) {
  std::string path;
  const std::string msg = loadError("sky:\n  enabled: true\n  bogus: 2\n", &path);
  ASSERT_FALSE(msg.empty());
  EXPECT_TRUE(contains(msg, "sky.bogus")) << msg;
  EXPECT_TRUE(contains(msg, path)) << msg;
  // A key of another section is unknown in this one.
  const std::string msg2 = loadError("ndvi:\n  local_weight: 0.5\n");
  EXPECT_TRUE(contains(msg2, "ndvi.local_weight")) << msg2;
}

TEST_F(ConfigErrors, WrongTypeNamesTheKey) {
  std::string path;
  std::string msg = loadError("max_disparity: lots\n", &path);
  ASSERT_FALSE(msg.empty());
  EXPECT_TRUE(contains(msg, "max_disparity")) << msg;
  EXPECT_TRUE(contains(msg, path)) << msg;

  msg = loadError("sky:\n  enabled: maybe\n");
  EXPECT_TRUE(contains(msg, "sky.enabled")) << msg;

  msg = loadError("descriptor:\n  local_weight: [1, 2]\n");
  EXPECT_TRUE(contains(msg, "descriptor.local_weight")) << msg;

  msg = loadError("max_disparity: 2.5\n");
  EXPECT_TRUE(contains(msg, "max_disparity")) << msg;

  // A section that is not a mapping.
  msg = loadError("sky: 3\n");
  EXPECT_TRUE(contains(msg, "sky")) << msg;
}

TEST_F(ConfigErrors, OutOfRangeValueInFileNamesFileAndParameter) {
  std::string path;
  const std::string msg = loadError("descriptor:\n  local_weight: 1.5\n", &path);
  ASSERT_FALSE(msg.empty());
  EXPECT_TRUE(contains(msg, "descriptor.local_weight")) << msg;
  EXPECT_TRUE(contains(msg, path)) << msg;
}

TEST_F(ConfigErrors, InvalidYaml) {
  std::string path;
  const std::string msg = loadError("sky: [unclosed\n", &path);
  ASSERT_FALSE(msg.empty());
  EXPECT_TRUE(contains(msg, path)) << msg;
}

TEST_F(ConfigErrors, UnknownChoiceNamesFileKeyAndChoices) {
  std::string path;
  std::string msg = loadError("aggregation:\n  method: median\n", &path);
  EXPECT_TRUE(contains(msg, path)) << msg;
  EXPECT_TRUE(contains(msg, "aggregation.method")) << msg;
  EXPECT_TRUE(contains(msg, "none, box, sgm")) << msg;
  EXPECT_TRUE(contains(msg, "'median'")) << msg;
  msg = loadError("backend: cuda\n", &path);
  EXPECT_TRUE(contains(msg, path)) << msg;
  EXPECT_TRUE(contains(msg, "'backend'")) << msg;
  EXPECT_TRUE(contains(msg, "cpu, opencl, vulkan, auto")) << msg;
  // Spellings are exact: the YAML file format is lower case.
  EXPECT_TRUE(contains(loadError("backend: CPU\n"), "backend"));
  EXPECT_TRUE(contains(loadError("aggregation:\n  method: [sgm]\n"), "aggregation.method"));
}

TEST_F(ConfigYaml, EveryChoiceRoundTripsThroughItsString) {
  using msstereo::AggregationMethod;
  using msstereo::BackendKind;
  const std::pair<AggregationMethod, const char*> methods[] = {{AggregationMethod::kNone, "none"},
                                                               {AggregationMethod::kBox, "box"},
                                                               {AggregationMethod::kSgm, "sgm"}};
  for (const auto& [value, text] : methods) {
    EXPECT_STREQ(msstereo::toString(value), text);
    AggregationMethod parsed =
        value == AggregationMethod::kNone ? AggregationMethod::kSgm : AggregationMethod::kNone;
    msstereo::parseChoice(text, parsed);
    EXPECT_EQ(parsed, value) << text;
    const Config c = loadConfig(write("m.yaml", std::string("aggregation:\n  method: ") + text));
    EXPECT_EQ(c.aggregation.method, value) << text;
    EXPECT_TRUE(contains(msstereo::configToYaml(c), std::string("  method: ") + text + "  #"));
  }
  const std::pair<BackendKind, const char*> backends[] = {{BackendKind::kCpu, "cpu"},
                                                          {BackendKind::kOpenCl, "opencl"},
                                                          {BackendKind::kVulkan, "vulkan"},
                                                          {BackendKind::kAuto, "auto"}};
  for (const auto& [value, text] : backends) {
    EXPECT_STREQ(msstereo::toString(value), text);
    BackendKind parsed = value == BackendKind::kCpu ? BackendKind::kAuto : BackendKind::kCpu;
    msstereo::parseChoice(text, parsed);
    EXPECT_EQ(parsed, value) << text;
    Config c;
    c.backend = value;
    EXPECT_TRUE(contains(msstereo::configToYaml(c), std::string("\nbackend: ") + text + "  #"));
  }
}

TEST(ConfigValidate, DefaultsAreValid) {
  EXPECT_NO_THROW(validateConfig(Config{}));
}

TEST(ConfigValidate, RejectsOutOfRangeNamingTheParameter) {
  struct Case {
    const char* name;
    void (*change)(Config&);
  };
  const Case cases[] = {
      {"descriptor.local_weight", [](Config& c) { c.descriptor.local_weight = 1.5; }},
      {"descriptor.local_weight", [](Config& c) { c.descriptor.local_weight = -0.1; }},
      {"max_disparity", [](Config& c) { c.max_disparity = 0; }},
      {"max_disparity", [](Config& c) { c.max_disparity = 5000; }},
      {"aggregation.sgm_p1", [](Config& c) { c.aggregation.sgm_p1 = 400; }},  // > sgm_p2
      {"aggregation.box_radius", [](Config& c) { c.aggregation.box_radius = -1; }},
      {"threads", [](Config& c) { c.threads = -2; }},
      {"sky.never_sky_below", [](Config& c) { c.sky.never_sky_below = 1.5; }},
      {"sky.downscale", [](Config& c) { c.sky.downscale = 0; }},
      {"enhance.median_kernel", [](Config& c) { c.enhance.median_kernel = 9; }},
      {"descriptor.local_radius", [](Config& c) { c.descriptor.local_radius = 0; }},
      {"descriptor.area_radius", [](Config& c) { c.descriptor.area_radius = 32; }},
      {"segmentation.downsample", [](Config& c) { c.segmentation.downsample = 0; }},
      {"exclusion.no_overlap_columns", [](Config& c) { c.exclusion.no_overlap_columns = -2; }},
      {"superpixel.histogram_bins", [](Config& c) { c.superpixel.histogram_bins = 0; }},
      {"superpixel.min_support", [](Config& c) { c.superpixel.min_support = 1.1; }},
      {"refine_cluster.gradient_threshold",
       [](Config& c) { c.refine_cluster.gradient_threshold = 0.0; }},
      {"subpixel.search_radius", [](Config& c) { c.subpixel.search_radius = -1; }},
      {"ndvi.threshold", [](Config& c) { c.ndvi.threshold = 1.5; }},
      {"ndvi.min_signal", [](Config& c) { c.ndvi.min_signal = -0.01; }},
  };
  for (const Case& k : cases) {
    Config c;
    k.change(c);
    const std::string msg = validateError(c);
    ASSERT_FALSE(msg.empty()) << k.name << " not rejected";
    EXPECT_TRUE(contains(msg, k.name)) << msg;
  }
}

TEST(ConfigValidate, BoxRadiusWithinAggregatorLimit) {
  // aggregateCosts supports radius 0..7 (16-bit window sums); a larger box_radius must be
  // rejected here, naming the parameter, instead of failing inside the pipeline.
  Config c;
  c.aggregation.box_radius = 7;
  EXPECT_NO_THROW(validateConfig(c));
  c.aggregation.box_radius = 8;
  const std::string msg = validateError(c);
  ASSERT_FALSE(msg.empty()) << "box_radius 8 accepted, but aggregateCosts throws for radius > 7";
  EXPECT_TRUE(contains(msg, "aggregation.box_radius")) << msg;
}

TEST(ConfigValidate, AcceptsRangeLimits) {
  Config c;
  c.max_disparity = 1;
  c.descriptor.local_weight = 0.0;
  c.aggregation.method = msstereo::AggregationMethod::kNone;
  c.exclusion.no_overlap_columns = -1;
  c.ndvi.threshold = -1.0;
  EXPECT_NO_THROW(validateConfig(c));
  c.max_disparity = 4096;
  c.descriptor.local_weight = 1.0;
  c.aggregation.method = msstereo::AggregationMethod::kBox;
  c.aggregation.sgm_p1 = c.aggregation.sgm_p2 = 4096;
  c.ndvi.threshold = 1.0;
  EXPECT_NO_THROW(validateConfig(c));
}
