// Robustness of `msstereo capture` (issue 12, items 7, 14, 19, 20): values that ran silently with
// a default, crashed the camera stack or grew memory without bound; a folder of an earlier
// capture overwritten in part; user errors that exited 1 or 3.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "test_robust_support.hpp"

namespace fs = std::filesystem;

namespace {

class RobustCapture : public msstereo::test::RobustTest {
 protected:
  std::vector<std::string> capture(const std::vector<std::string>& extra) const {
    std::vector<std::string> a = {"capture",  "--fake", "--out",  path("k"),
                                  "--frames", "2",      "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
};

// Item 7: --max-disparity -5 silently ran with 100; focal and baseline the same.
TEST_F(RobustCapture, OutOfRangeProcessOptionsAreRefused) {
  for (const auto& [option, value] :
       std::vector<std::pair<std::string, std::string>>{{"--max-disparity", "-5"},
                                                        {"--max-disparity", "0"},
                                                        {"--focal", "-1"},
                                                        {"--baseline", "1e-300"}}) {
    SCOPED_TRACE(option + " " + value);
    auto args = capture({"--process", option, value});
    if (option != "--focal") args.insert(args.end(), {"--focal", "100"});
    if (option != "--baseline") args.insert(args.end(), {"--baseline", "0.1"});
    expectError(run(args, 30), {option});
    EXPECT_FALSE(fs::exists(path("k/pairs")));
  }
}

// --outputs without --process, or naming no output, is refused before anything is recorded.
TEST_F(RobustCapture, OutputsNeedProcessAndKnownNames) {
  expectError(run(capture({"--outputs", "disparity"}), 30), {"--outputs", "--process"});
  EXPECT_FALSE(fs::exists(path("k/pairs")));
  expectError(run(capture({"--process", "--focal", "100", "--baseline", "0.1", "--outputs",
                           "disparity,clouds,depth"}),
                  30),
              {"--outputs", "'depth'"});
  EXPECT_FALSE(fs::exists(path("k/pairs")));
}

// Items 14 and 20: sizes and buffer counts that crashed Aravis or grew memory, a frame timeout of
// 0 that called the camera lost (exit 3).
TEST_F(RobustCapture, CameraSettingsAreBounded) {
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"rgb_camera: {width: 100000, height: 100000}\n", "rgb_camera.width"},
           {"nir_camera: {width: 16000, height: 16000}\n", "megapixels"},
           {"buffers: 1000000\n", "buffers"},
           {"frame_timeout_ms: 0\n", "frame_timeout_ms"},
           {"pair_tolerance_ms: .nan\n", "pair_tolerance_ms"}}) {
    SCOPED_TRACE(text);
    writeText("cap.yaml", text);
    expectError(run(capture({"--config", path("cap.yaml")}), 30), {path("cap.yaml"), key});
  }
}

// Item 19: a second capture into the same folder overwrote pairs 0..N-1 and kept the rest.
TEST_F(RobustCapture, NonEmptyFolderNeedsOverwrite) {
  auto three = capture({});
  three[5] = "3";  // --frames
  ASSERT_EQ(run(three, 60).code, 0);
  ASSERT_TRUE(fs::exists(path("k/pairs/000002_rgb.png")));
  writeText("k/mine.txt", "keep");
  const auto before = snapshot(path("k"));
  expectError(run(capture({}), 30), {path("k"), "--overwrite"});
  EXPECT_EQ(snapshot(path("k")), before);
  const auto r = run(capture({"--overwrite"}), 60);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(path("k/pairs/000001_rgb.png")));
  EXPECT_FALSE(fs::exists(path("k/pairs/000002_rgb.png")));  // nothing of the earlier capture
  EXPECT_EQ(msstereo::test::readText(path("k/mine.txt")), "keep");
}

// Item 20: --out in a place no folder can be made (here /proc, where even root cannot) was an
// internal error, exit 1, from the first pair's write.
TEST_F(RobustCapture, UncreatableOutFolderIsAUserError) {
  if (!fs::is_directory("/proc/self")) GTEST_SKIP() << "no /proc";
  auto a = capture({});
  a[3] = "/proc/msstereo-capture-test/k";
  expectError(run(a, 30), {"/proc/msstereo-capture-test/k", "cannot create"});
}

// Item 20: --out on a file, a Mono8 RGB camera with --process.
TEST_F(RobustCapture, UserErrorsExitTwoBeforeAnythingIsWritten) {
  writeText("file", "x");
  auto a = capture({});
  a[3] = path("file");
  expectError(run(a, 30), {path("file"), "not a folder"});
  writeText("mono.yaml", "rgb_camera: {pixel_format: Mono8}\n");
  expectError(run(capture({"--config", path("mono.yaml"), "--process", "--focal", "100",
                           "--baseline", "0.1"}),
                  30),
              {"colour"});
  EXPECT_FALSE(fs::exists(path("k")));
}

}  // namespace
