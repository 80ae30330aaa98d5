// `msstereo process --pairs DIR`: every pair of a folder through one pipeline, one complete
// output folder per frame, a summary, and an interrupted run that leaves finished frames whole.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <thread>

#include "cli/process_command.hpp"
#include "msstereo/outputs.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

extern char** environ;

namespace {

const std::string kCase = std::string(MSSTEREO_DATA_DIR) + "/xspectral-warped/epfl-0009";

class ProcessPairs : public msstereo::test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    if (!fs::exists(kCase + "/rgb.png")) GTEST_SKIP() << "no data at " << kCase;
    rgb_ = cv::imread(kCase + "/rgb.png", cv::IMREAD_COLOR);
    nir_ = cv::imread(kCase + "/nir.png", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(rgb_.empty());
    ASSERT_FALSE(nir_.empty());
  }

  // Pair `n` cut from the real case: the same window of both views, shifted per pair.
  void writePair(const fs::path& dir, int n, cv::Size size) const {
    fs::create_directories(dir);
    const cv::Rect r(20 * n, 10 * n, size.width, size.height);
    char stem[16];
    std::snprintf(stem, sizeof stem, "%06d", n);
    cv::imwrite((dir / (std::string(stem) + "_rgb.png")).string(), rgb_(r));
    cv::imwrite((dir / (std::string(stem) + "_nir.png")).string(), nir_(r));
  }

  msstereo::cli::ProcessRequest request() const {
    msstereo::cli::ProcessRequest req;
    req.config.max_disparity = 32;
    req.geometry.focal_px = 1100;
    req.geometry.baseline_m = 0.048;
    req.quiet = true;
    return req;
  }

  static void expectCompleteFrame(const fs::path& frame) {
    for (const auto& name : msstereo::outputFileNames())
      EXPECT_TRUE(fs::is_regular_file(frame / name)) << frame / name;
    for (const auto& e : fs::directory_iterator(frame))
      EXPECT_NE(e.path().filename().string()[0], '.') << "temporary left: " << e.path();
  }

  cv::Mat rgb_, nir_;
};

TEST_F(ProcessPairs, EveryPairGetsTheOutputsOfASingleProcessCall) {
  const fs::path in = dir_ / "pairs";
  for (int n = 0; n < 3; ++n) writePair(in, n, cv::Size(161, 97));
  ASSERT_EQ(msstereo::cli::runProcessPairs(request(), in.string()), 0);

  const auto summary = nlohmann::json::parse(msstereo::test::readText(in / "summary.json"));
  EXPECT_EQ(summary["frames_processed"], 3);
  EXPECT_EQ(summary["interrupted"], false);
  EXPECT_GT(summary["peak_rss_mb"].get<double>(), 1.0);
  ASSERT_EQ(summary["frames"].size(), 3u);
  for (int n = 0; n < 3; ++n) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "%06d", n);
    const fs::path frame = in / "frames" / stem;
    expectCompleteFrame(frame);
    EXPECT_EQ(summary["frames"][n]["name"], stem);
    // The reused pipeline gives what a fresh `process` call gives for the same pair.
    auto single = request();
    single.rgb_path = (in / (std::string(stem) + "_rgb.png")).string();
    single.nir_path = (in / (std::string(stem) + "_nir.png")).string();
    single.out_dir = (dir_ / ("single-" + std::string(stem))).string();
    msstereo::cli::runProcess(single);
    EXPECT_EQ(msstereo::test::readText(frame / "disparity.pfm"),
              msstereo::test::readText(fs::path(single.out_dir) / "disparity.pfm"))
        << stem;
    EXPECT_EQ(msstereo::test::readText(frame / "cloud_rgb.pcd"),
              msstereo::test::readText(fs::path(single.out_dir) / "cloud_rgb.pcd"))
        << stem;
  }
}

TEST_F(ProcessPairs, OutGoesElsewhereAndIncompletePairsAreLeftOut) {
  const fs::path in = dir_ / "pairs";
  writePair(in, 0, cv::Size(97, 64));
  writePair(in, 1, cv::Size(97, 64));
  fs::remove(in / "000001_nir.png");  // a capture stopped between the two images
  auto req = request();
  req.out_dir = (dir_ / "out").string();
  ASSERT_EQ(msstereo::cli::runProcessPairs(req, in.string()), 0);
  expectCompleteFrame(dir_ / "out" / "frames" / "000000");
  EXPECT_FALSE(fs::exists(dir_ / "out" / "frames" / "000001"));
  EXPECT_FALSE(fs::exists(in / "frames"));
  const auto summary =
      nlohmann::json::parse(msstereo::test::readText(dir_ / "out" / "summary.json"));
  EXPECT_EQ(summary["frames_processed"], 1);
}

TEST_F(ProcessPairs, OutputsSelectsTheFilesOfEveryFrame) {
  const fs::path in = dir_ / "pairs";
  for (int n = 0; n < 2; ++n) writePair(in, n, cv::Size(97, 64));
  auto req = request();
  req.outputs = msstereo::selectOutputs("disparity.pfm,traversability,obstacles", "--outputs");
  ASSERT_EQ(msstereo::cli::runProcessPairs(req, in.string()), 0);
  for (const char* frame : {"000000", "000001"}) {
    std::set<std::string> present;
    for (const auto& e : fs::directory_iterator(in / "frames" / frame))
      present.insert(e.path().filename().string());
    EXPECT_EQ(present, (std::set<std::string>{"disparity.pfm", "report.json", "traversability.png",
                                              "traversability.pgm", "traversability.yaml",
                                              "obstacles.json"}))
        << frame;
  }
}

TEST_F(ProcessPairs, ABadPairStopsTheRunAfterTheFramesBeforeIt) {
  // A pair that cannot be read stops the run at its turn: frames 0 and 1 complete (the writer's
  // frame in flight finished), nothing of frame 2, and the message names the file.
  const fs::path in = dir_ / "pairs";
  for (int n = 0; n < 4; ++n) writePair(in, n, cv::Size(97, 64));
  const std::string bad = (in / "000002_nir.png").string();
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << "not a PNG";
  try {
    msstereo::cli::runProcessPairs(request(), in.string());
    ADD_FAILURE() << "no error";
  } catch (const msstereo::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("NIR image '" + bad + "'"), std::string::npos) << e.what();
  }
  expectCompleteFrame(in / "frames" / "000000");
  expectCompleteFrame(in / "frames" / "000001");
  EXPECT_FALSE(fs::exists(in / "frames" / "000002"));
  EXPECT_FALSE(fs::exists(in / "frames" / "000003"));
}

TEST_F(ProcessPairs, TraversabilityUsesTheRunsConfig) {
  // The step ran with the default settings in --pairs; the grid must be the one the config asks
  // for, as in a single `process` call.
  const fs::path in = dir_ / "pairs";
  writePair(in, 0, cv::Size(161, 97));
  auto req = request();
  req.config.traversability.cell_size = 0.125;
  req.config.traversability.range_max = 4.0;
  ASSERT_EQ(msstereo::cli::runProcessPairs(req, in.string()), 0);
  const std::string map =
      msstereo::test::readText(in / "frames" / "000000" / "traversability.yaml");
  EXPECT_NE(map.find("resolution: 0.125\n"), std::string::npos) << map;
  const auto report =
      nlohmann::json::parse(msstereo::test::readText(in / "frames" / "000000" / "report.json"));
  EXPECT_TRUE(report["timings_ms_median"].contains("traversability")) << report.dump();
}

TEST_F(ProcessPairs, BadConfigLeavesNoOutputFolder) {
  // The config is checked once, by the Pipeline at the first frame; nothing is created before.
  const fs::path in = dir_ / "pairs";
  writePair(in, 0, cv::Size(161, 97));
  auto req = request();
  req.config.descriptor.local_weight = 2.0;
  try {
    msstereo::cli::runProcessPairs(req, in.string());
    ADD_FAILURE() << "no error";
  } catch (const msstereo::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("descriptor.local_weight"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(in / "frames"));
}

TEST_F(ProcessPairs, EmptyOrMissingFolderIsAnInputError) {
  fs::create_directories(dir_ / "empty");
  EXPECT_THROW(msstereo::cli::runProcessPairs(request(), (dir_ / "empty").string()),
               msstereo::InputError);
  EXPECT_THROW(msstereo::cli::runProcessPairs(request(), (dir_ / "missing").string()),
               msstereo::InputError);
  EXPECT_FALSE(fs::exists(dir_ / "empty" / "frames"));
}

TEST_F(ProcessPairs, InterruptLeavesFinishedFramesComplete) {
  const fs::path in = dir_ / "pairs";
  const int pairs = 12;
  for (int n = 0; n < pairs; ++n) writePair(in, n, cv::Size(320, 240));
  const std::string cli = MSSTEREO_CLI;
  const std::vector<std::string> args = {cli,           "process",         "--pairs", in.string(),
                                         "--rectified", "--focal",         "1100",    "--baseline",
                                         "0.048",       "--max-disparity", "48",      "--quiet"};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, cli.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  // Interrupt as soon as the first frame is written.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(in / "frames" / "000000" / "report.json") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  const auto summary = nlohmann::json::parse(msstereo::test::readText(in / "summary.json"));
  const int done = summary["frames_processed"];
  if (done == pairs) GTEST_SKIP() << "the run finished before the interrupt arrived";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_EQ(summary["interrupted"], true);
  EXPECT_GE(done, 1);
  int folders = 0;
  for (const auto& e : fs::directory_iterator(in / "frames")) {
    ++folders;
    expectCompleteFrame(e.path());
  }
  EXPECT_EQ(folders, done) << "every frame in the summary, and only those, has a folder";
}

TEST_F(ProcessPairs, CliRejectsPairsWithSingleImages) {
  const std::string cmd = std::string(MSSTEREO_CLI) + " process --pairs " +
                          msstereo::test::shellQuote(dir_.string()) +
                          " --rgb a.png --rectified --focal 1 --baseline 1 2>/dev/null";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
}

}  // namespace
