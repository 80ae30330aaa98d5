// Helpers of the robustness tests (test_robust_*.cpp): running the CLI with a time limit, a small
// textured stereo pair, and snapshots of a folder to prove that a failed run changed nothing.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace msstereo::test {

struct RobustRun {
  int code = -1;  ///< exit status; 124 when the time limit killed it, -1 on a signal
  std::string out, err;
};

/// A test folder plus the CLI runner every robustness test uses.
class RobustTest : public TempDirTest {
 protected:
  /// Runs `msstereo ARGS...` under `timeout` (a hang is a failure, not a stuck suite).
  RobustRun run(const std::vector<std::string>& args, int seconds = 120) const {
    std::string cmd = "timeout -s KILL " + std::to_string(seconds) + " " + shellQuote(MSSTEREO_CLI);
    for (const auto& a : args) cmd += " " + shellQuote(a);
    const std::string out = path("stdout.txt"), err = path("stderr.txt");
    cmd += " >" + shellQuote(out) + " 2>" + shellQuote(err) + " </dev/null";
    const int status = std::system(cmd.c_str());
    RobustRun r;
    if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
    if (r.code == 137) r.code = 124;
    r.out = readText(out);
    r.err = readText(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
  }

  /// Exit 2 with every needle in the message.
  void expectError(const RobustRun& r, const std::vector<std::string>& needles) const {
    EXPECT_EQ(r.code, 2) << "stderr: " << r.err;
    for (const auto& n : needles)
      EXPECT_NE(r.err.find(n), std::string::npos)
          << "message does not name '" << n << "': " << r.err;
  }

  /// A textured RGB image and its NIR view shifted by `shift` px (RGB left), written as
  /// rgb.png / nir.png.
  void writePair(int width = 96, int height = 64, int shift = 4) const {
    cv::RNG rng(7);
    cv::Mat coarse((height + 3) / 4, (width + shift + 3) / 4, CV_8UC3), scene;
    rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
    cv::resize(coarse, scene, cv::Size(width + shift, height), 0, 0, cv::INTER_CUBIC);
    cv::Mat gray;
    cv::cvtColor(scene, gray, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE(cv::imwrite(path("rgb.png"), scene(cv::Rect(0, 0, width, height))));
    ASSERT_TRUE(cv::imwrite(path("nir.png"), gray(cv::Rect(shift, 0, width, height))));
  }

  /// `process` on rgb.png / nir.png into out/, rectified geometry, plus `extra`.
  std::vector<std::string> processArgs(const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> a = {"process",         "--rgb", path("rgb.png"), "--nir",
                                  path("nir.png"),   "--out", path("out"),     "--rectified",
                                  "--focal",         "100",   "--baseline",    "0.1",
                                  "--max-disparity", "16",    "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }

  /// Every file below `root` with its bytes (an empty map for a missing folder).
  static std::map<std::string, std::string> snapshot(const std::filesystem::path& root) {
    std::map<std::string, std::string> files;
    std::error_code ec;
    if (!std::filesystem::exists(root, ec)) return files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
      const std::string rel = std::filesystem::relative(e.path(), root).string();
      files[rel] = e.is_directory() ? std::string("<folder>") : readText(e.path());
    }
    return files;
  }

  void writeText(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
  }
};

}  // namespace msstereo::test
