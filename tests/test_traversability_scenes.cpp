// Traversability end to end: `msstereo synth` -> `process` -> `eval --scene --traversability` as a
// user runs them (files, report.json, exit codes), and floors on rendered scenes through the
// whole pipeline (the matcher's disparity, not the exact one). Scenes are rendered at 640x512
// (f = 550 px, 50 disparities) to keep the run short; the README table is at full size.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "msstereo/pipeline.hpp"
#include "msstereo/scene.hpp"
#include "msstereo/scene_scores.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/traversability_files.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

class TraversabilityCli : public msstereo::test::TempDirTest {
 protected:
  int msstereo(const std::vector<std::string>& args, std::string& output) const {
    std::string cmd = msstereo::test::shellQuote(MSSTEREO_CLI);
    for (const auto& a : args) cmd += " " + msstereo::test::shellQuote(a);
    const std::string log = path("log.txt");
    const int status = std::system((cmd + " >" + log + " 2>&1").c_str());
    output = msstereo::test::readText(log);
    fs::remove(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

// The pipeline on a scene at 640x512 with default settings, then the step, then the scores
// through the files (as `eval` reads them).
msstereo::TraversabilityScores scoreScene(const std::string& name, const std::string& dir) {
  msstereo::SceneSpec spec = msstereo::namedScene(name);
  msstereo::resizeSceneRig(spec, 640, 512);
  const msstereo::RenderedScene scene = msstereo::renderScene(spec);
  msstereo::Config config;
  config.max_disparity = 50;
  config.exclusion.gray_card_rows = spec.rig.gray_card_rows;
  const msstereo::PipelineResult r = msstereo::runPipeline(scene.rgb, scene.nir, config, true);
  const msstereo::TraversabilityMap m = msstereo::computeTraversability(
      r.disparity, r.classes, r.sky, r.confidence, scene.geometry, config.traversability);
  const msstereo::TraversabilityFiles f = msstereo::traversabilityFiles(m);
  fs::create_directories(dir);
  std::ofstream(dir + "/traversability.yaml") << f.map_yaml;
  std::ofstream(dir + "/obstacles.json") << f.obstacles_json;
  cv::imwrite(dir + "/traversability_classes.png", f.classes);
  const msstereo::TraversabilityScores s =
      msstereo::scoreTraversability(spec, msstereo::readTraversabilityOutput(dir));
  for (const auto& o : s.objects)
    std::printf("%s: %s at %.2f m %s (error %.3f m)\n", name.c_str(), o.name.c_str(), o.distance,
                o.detected ? "detected" : "missed", o.position_error);
  std::printf(
      "%s: ground height %.3f m pitch %.2f deg; false obstacle share %.2f %% of %ld; "
      "free-space accuracy %.2f %% of %ld\n",
      name.c_str(), m.ground.height_m, m.ground.pitch_deg, s.false_obstacle_share, s.grass_cells,
      s.free_space_accuracy, s.free_cells);
  return s;
}

}  // namespace

TEST_F(TraversabilityCli, ProcessWritesTheFilesAndEvalScoresThem) {
  std::string out;
  ASSERT_EQ(
      msstereo({"synth", "--scene", "posts-1-4m", "--width", "320", "--out", path("scene")}, out),
      0)
      << out;
  {
    std::ofstream c(path("config.yaml"));
    c << "exclusion:\n  gray_card_rows: 10\n";
  }
  ASSERT_EQ(msstereo({"process", "--rgb", path("scene/rgb.png"), "--nir", path("scene/nir.png"),
                      "--calib", path("scene/calib.yaml"), "--max-disparity", "32", "--config",
                      path("config.yaml"), "--out", path("out")},
                     out),
            0)
      << out;
  EXPECT_NE(out.find("traversability"), std::string::npos) << "no step timing:\n" << out;
  for (const char* f : {"traversability.png", "traversability.pgm", "traversability.yaml",
                        "traversability_classes.png", "obstacles.json", "overlay.png"})
    EXPECT_TRUE(fs::is_regular_file(path("out/") + f)) << f;
  const auto report = nlohmann::json::parse(msstereo::test::readText(path("out/report.json")));
  const auto& ground = report.at("traversability").at("ground");
  EXPECT_TRUE(ground.at("valid").get<bool>());
  EXPECT_NEAR(ground.at("camera_height_m").get<double>(), 0.5, 0.05);
  EXPECT_NEAR(ground.at("pitch_deg").get<double>(), 6.0, 1.5);
  EXPECT_GT(ground.at("inlier_share").get<double>(), 0.3);
  EXPECT_TRUE(report.at("timings_ms_median").contains("traversability"));

  ASSERT_EQ(
      msstereo({"eval", "--scene", path("scene"), "--traversability", path("out"), "--json"}, out),
      0)
      << out;
  const auto scores = nlohmann::json::parse(out).at("traversability");
  ASSERT_EQ(scores.at("objects").size(), 4u);  // the four posts; the hedge is not solid
  EXPECT_GT(scores.at("free_cells").get<long>(), 500);
  // The post at 1 m is 22 px wide at this size: found.
  EXPECT_TRUE(scores.at("objects")[0].at("detected").get<bool>()) << scores.dump(1);

  // Bad use: exit 2 with the reason.
  EXPECT_EQ(msstereo({"eval", "--scene", path("scene")}, out), 2);
  EXPECT_NE(out.find("--traversability"), std::string::npos) << out;
  EXPECT_EQ(msstereo({"eval", "--scene", path("scene"), "--traversability", path("nowhere")}, out),
            2);
  EXPECT_NE(out.find("traversability.yaml"), std::string::npos) << out;
}

// Floors with today's matcher, a few points below what was measured on 2026-12-15 at 640x512
// (printed lines; README "Traversability" has the full-size table): posts-1-4m all four posts
// found, free-space accuracy 86.9 %; blossoms-dry-grass false obstacle share 2.7 % of 1152 grass
// cells, free-space accuracy 98.7 %. A regression of the step or the matcher that loses the near
// posts, or that calls blossoms and dry grass obstacles, breaks them.
TEST_F(TraversabilityCli, FloorsOnRenderedScenes) {
  const auto posts = scoreScene("posts-1-4m", path("posts"));
  ASSERT_EQ(posts.objects.size(), 4u);
  EXPECT_TRUE(posts.objects[0].detected);  // 1 m
  EXPECT_TRUE(posts.objects[1].detected);  // 2 m
  EXPECT_GE(posts.free_space_accuracy, 82.0);

  const auto flowers = scoreScene("blossoms-dry-grass", path("flowers"));
  EXPECT_GT(flowers.grass_cells, 500);
  EXPECT_LE(flowers.false_obstacle_share, 5.0);
  EXPECT_GE(flowers.free_space_accuracy, 95.0);
}
