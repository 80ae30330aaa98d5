// End-to-end runs of the `msstereo` executable on the real data in ../shared/data (see its
// MANIFEST.md): accuracy guards on the cross-spectral Middlebury pairs, sanity checks on the real
// RGB/NIR pairs, and consistency of the written point clouds with the disparity map.
#include <gtest/gtest.h>

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <sys/wait.h>
#include <unistd.h>
#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"

namespace fs = std::filesystem;

using msstereo::test::shellQuote;

using msstereo::test::readText;

namespace {

const fs::path kDataDir = MSSTEREO_DATA_DIR;
// tests/ is one level below the repository root.
const fs::path kRepoRoot = fs::path(__FILE__).parent_path().parent_path();

// True when `folder` exists. Otherwise the test is skipped with a message naming the folder, or
// fails when the CI environment variable is set (CI must not silently lose its data).
bool haveFolder(const fs::path& folder) {
  std::error_code ec;
  if (fs::is_directory(folder, ec)) return true;
  if (std::getenv("CI") != nullptr) {
    ADD_FAILURE() << "data folder " << folder << " is missing (CI is set, so this is an error)";
  } else {
    // GTEST_SKIP returns void, hence the lambda; the caller returns on false.
    [&] { GTEST_SKIP() << "data folder missing: " << folder.string(); }();
  }
  return false;
}

class EndToEndTest : public msstereo::test::TempDirTest {
 protected:
  // Runs `msstereo process` on a pair; returns the exit code and keeps stderr for messages.
  int process(const fs::path& rgb, const fs::path& nir, const fs::path& out,
              const std::vector<std::string>& extra) {
    std::string cmd = shellQuote(MSSTEREO_CLI) + " process --rgb " + shellQuote(rgb.string()) +
                      " --nir " + shellQuote(nir.string()) + " --out " + shellQuote(out.string());
    for (const auto& a : extra) cmd += " " + shellQuote(a);
    const fs::path err = dir_ / "stderr.txt";
    cmd += " --quiet >/dev/null 2>" + shellQuote(err.string());
    const int status = std::system(cmd.c_str());
    last_stderr_ = readText(err);
    return (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  }

  std::string last_stderr_;
};

struct DisparityStats {
  long pixels = 0, finite = 0, positive = 0;
  double median = std::nan("");
};

DisparityStats statsOf(const cv::Mat& d) {
  DisparityStats s;
  std::vector<float> values;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const float v = d.at<float>(y, x);
      ++s.pixels;
      if (!std::isfinite(v)) continue;
      ++s.finite;
      s.positive += v > 0.0f;
      values.push_back(v);
    }
  if (!values.empty()) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    s.median = values[values.size() / 2];
  }
  return s;
}

// Checks every output of a run in `out`: all files present and non-empty, the NDVI TIFF is
// float with some values, the report agrees with the disparity map, and the classified cloud has
// one point per positive disparity, coloured by class, in front of the camera.
void checkOutputs(const fs::path& out, const cv::Mat& disparity, int max_disparity) {
  for (const auto& n : msstereo::outputFileNames()) {
    const fs::path p = out / n;
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_GT(fs::file_size(p), 0u) << p;
  }

  const cv::Mat ndvi = cv::imread((out / "ndvi.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(ndvi.empty()) << "ndvi.tiff unreadable";
  EXPECT_EQ(ndvi.type(), CV_32FC1);
  EXPECT_EQ(ndvi.size(), disparity.size());
  if (ndvi.type() == CV_32FC1) {
    long finite = 0;
    for (int y = 0; y < ndvi.rows; ++y)
      for (int x = 0; x < ndvi.cols; ++x) finite += std::isfinite(ndvi.at<float>(y, x));
    EXPECT_GT(finite, 0) << "ndvi.tiff has no finite value";
  }

  const DisparityStats s = statsOf(disparity);
  double lo = 0, hi = 0;
  cv::Mat finite_mask = disparity == disparity;  // false for NaN
  if (s.finite > 0) {
    cv::minMaxLoc(disparity, &lo, &hi, nullptr, nullptr, finite_mask);
    EXPECT_GE(lo, -0.5) << "disparity below the searched range";
    EXPECT_LE(hi, max_disparity + 0.5) << "disparity above --max-disparity " << max_disparity;
  }

  // disparity16.png is the same map in KITTI units (1/256 px).
  const cv::Mat d16 = msstereo::readDisparity16((out / "disparity16.png").string());
  ASSERT_EQ(d16.size(), disparity.size());
  long d16_mismatch = 0;
  for (int y = 0; y < d16.rows; ++y)
    for (int x = 0; x < d16.cols; ++x) {
      const float a = disparity.at<float>(y, x), b = d16.at<float>(y, x);
      if (std::isfinite(a) && a > 0.0f) {
        d16_mismatch += !(std::abs(a - b) <= 1.0f / 256);
      } else if (!std::isfinite(a)) {
        d16_mismatch += std::isfinite(b);
      }
    }
  EXPECT_EQ(d16_mismatch, 0) << "disparity16.png disagrees with disparity.pfm";

  const auto report = nlohmann::json::parse(readText(out / "report.json"));
  EXPECT_EQ(report.at("image").at("width").get<int>(), disparity.cols);
  EXPECT_EQ(report.at("image").at("height").get<int>(), disparity.rows);
  long sky = 0;
  if (report.contains("counts")) {
    const auto& counts = report.at("counts");
    if (counts.contains("valid_disparity")) {
      EXPECT_EQ(counts.at("valid_disparity").get<long>(), s.finite);
    }
    if (counts.contains("sky")) sky = counts.at("sky").get<long>();
  }

  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile<pcl::PointXYZRGB>((out / "cloud_classified.pcd").string(), cloud),
            0);
  // Sky pixels carry no disparity, so every positive finite disparity gives exactly one point.
  EXPECT_EQ(static_cast<long>(cloud.size()), s.positive) << "sky pixels: " << sky;
  long bad_colour = 0, bad_z = 0;
  for (const auto& p : cloud) {
    const bool green = p.r == 0 && p.g == 255 && p.b == 0;
    const bool red = p.r == 255 && p.g == 0 && p.b == 0;
    const bool grey = p.r == 128 && p.g == 128 && p.b == 128;
    bad_colour += !(green || red || grey);
    bad_z += !(std::isfinite(p.z) && p.z > 0.0f);
  }
  EXPECT_EQ(bad_colour, 0) << "points coloured other than green, red or grey";
  EXPECT_EQ(bad_z, 0) << "points with z <= 0 or not finite";

  // Points come in raster order of the pixels with a positive disparity: check the reprojection
  // z = f b / d, x = (u - cx) z / f, y = (v - cy) z / f with the geometry of the report.
  const auto& g = report.at("geometry");
  const double f = g.at("focal_px").get<double>(), b = g.at("baseline_m").get<double>();
  const double cx = g.at("cx").get<double>(), cy = g.at("cy").get<double>();
  if (static_cast<long>(cloud.size()) == s.positive) {
    std::size_t k = 0;
    long bad_xyz = 0;
    for (int v = 0; v < disparity.rows; ++v)
      for (int u = 0; u < disparity.cols; ++u) {
        const float d = disparity.at<float>(v, u);
        if (!(std::isfinite(d) && d > 0.0f)) continue;
        const auto& p = cloud[k++];
        const double z = f * b / d;
        const double tol = 1e-4 * std::max(1.0, z);
        bad_xyz += !(std::abs(p.z - z) <= tol && std::abs(p.x - (u - cx) * z / f) <= tol &&
                     std::abs(p.y - (v - cy) * z / f) <= tol);
      }
    EXPECT_EQ(bad_xyz, 0) << "points that do not reproject their pixel's disparity";
  }

  // The RGB-coloured clouds hold the same points.
  pcl::PointCloud<pcl::PointXYZRGB> rgb_cloud, ply_cloud;
  // PCL's PLY reader warns about the camera element its own writer adds.
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  ASSERT_EQ(pcl::io::loadPCDFile<pcl::PointXYZRGB>((out / "cloud_rgb.pcd").string(), rgb_cloud), 0);
  EXPECT_EQ(rgb_cloud.size(), cloud.size());
  ASSERT_EQ(
      pcl::io::loadPLYFile<pcl::PointXYZRGB>((out / "cloud_classified.ply").string(), ply_cloud),
      0);
  EXPECT_EQ(ply_cloud.size(), cloud.size());
  if (ply_cloud.size() == cloud.size() && !cloud.empty()) {
    EXPECT_FLOAT_EQ(ply_cloud.back().z, cloud.back().z);
    EXPECT_EQ(ply_cloud.back().r, cloud.back().r);
    EXPECT_EQ(ply_cloud.back().g, cloud.back().g);
    EXPECT_EQ(ply_cloud.back().b, cloud.back().b);
  }
}

// ---------------------------------------------------------------------------------------------
// (a) Cross-spectral Middlebury: accuracy against ground truth.

class EndToEndMiddlebury : public EndToEndTest {
 protected:
  void score(const std::string& scene, double max_bad2) {
    const fs::path folder = kDataDir / "xspectral-middlebury" / scene;
    if (!haveFolder(folder)) return;
    const fs::path config = kRepoRoot / "tools" / "configs" / "middlebury-indoor.yaml";
    ASSERT_TRUE(fs::exists(config)) << config;
    const fs::path out = dir_ / "out";
    const int code = process(folder / "rgb.png", folder / "nir.png", out,
                             {"--rectified", "--focal", "1000", "--baseline", "0.1",
                              "--max-disparity", "64", "--config", config.string()});
    ASSERT_EQ(code, 0) << last_stderr_;
    const cv::Mat disparity = msstereo::readPfm((out / "disparity.pfm").string());
    const cv::Mat gt = msstereo::readPfm((folder / "gt.pfm").string());
    ASSERT_EQ(disparity.size(), gt.size());
    const msstereo::DisparityScores s = msstereo::scoreDisparity(disparity, gt);
    std::printf(
        "[ xspectral %-5s ] bad-1 %.1f %%  bad-2 %.1f %%  bad-4 %.1f %%  mean error "
        "%.2f px  density %.1f %%\n",
        scene.c_str(), s.bad1, s.bad2, s.bad4, s.mean_error, s.density);
    RecordProperty("bad1", std::to_string(s.bad1));
    RecordProperty("bad2", std::to_string(s.bad2));
    RecordProperty("bad4", std::to_string(s.bad4));
    RecordProperty("mean_error", std::to_string(s.mean_error));
    RecordProperty("density", std::to_string(s.density));
    EXPECT_LE(s.bad2, max_bad2) << scene;
    EXPECT_GE(s.density, 80.0) << scene;
    checkOutputs(out, disparity, 64);
  }
};

TEST_F(EndToEndMiddlebury, Teddy) {
  score("teddy", 45.0);
}

TEST_F(EndToEndMiddlebury, Cones) {
  score("cones", 35.0);
}

// ---------------------------------------------------------------------------------------------
// (b) Real RGB/NIR pairs without ground truth: the run works and the result is plausible.

struct RealPair {
  fs::path rgb, nir;
};

// The RGB (left) and NIR (right) file of a PittsStereo / SANet folder, whichever naming it uses.
bool findPair(const fs::path& folder, RealPair& pair) {
  for (const auto& [rgb, nir] : {std::pair<const char*, const char*>{"left.png", "right.png"},
                                 {"01_target.png", "01_guidance.png"}}) {
    if (fs::exists(folder / rgb) && fs::exists(folder / nir)) {
      pair = {folder / rgb, folder / nir};
      return true;
    }
  }
  return false;
}

class EndToEndRealPairs : public EndToEndTest {
 protected:
  void check(const RealPair& pair, const std::string& name, int max_disparity, double median_min,
             double median_max) {
    SCOPED_TRACE(name);
    const fs::path out = dir_ / ("out-" + name);
    const int code = process(pair.rgb, pair.nir, out,
                             {"--rectified", "--focal", "800", "--baseline", "0.05",
                              "--max-disparity", std::to_string(max_disparity)});
    ASSERT_EQ(code, 0) << last_stderr_;
    const cv::Mat disparity = msstereo::readPfm((out / "disparity.pfm").string());
    const cv::Mat rgb = cv::imread(pair.rgb.string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(disparity.size(), rgb.size());
    const DisparityStats s = statsOf(disparity);
    const double finite_pct = 100.0 * s.finite / std::max(1L, s.pixels);
    std::printf("[ %-24s ] finite %.1f %%  median disparity %.2f px\n", name.c_str(), finite_pct,
                s.median);
    RecordProperty(name + "_finite_pct", std::to_string(finite_pct));
    RecordProperty(name + "_median", std::to_string(s.median));
    EXPECT_GE(finite_pct, 50.0);
    EXPECT_GE(s.median, median_min);
    EXPECT_LE(s.median, median_max);
    checkOutputs(out, disparity, max_disparity);
    fs::remove_all(out);
  }
};

TEST_F(EndToEndRealPairs, PittsStereo) {
  const fs::path root = kDataDir / "rgbnir-stereo" / "pittsstereo";
  if (!haveFolder(root)) return;
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory()) folders.push_back(e.path());
  std::sort(folders.begin(), folders.end());
  ASSERT_FALSE(folders.empty()) << root << " has no pair folders";
  for (const auto& folder : folders) {
    RealPair pair;
    if (!findPair(folder, pair)) {
      ADD_FAILURE() << folder << ": neither left.png/right.png nor 01_target.png/01_guidance.png";
      continue;
    }
    // Disparities are about 0-7 px; 24 leaves room without a wide excluded band.
    check(pair, "pitts-" + folder.filename().string(), 24, 0.0, 10.0);
  }
}

TEST_F(EndToEndRealPairs, SanetLab) {
  const fs::path folder = kDataDir / "rgbnir-stereo" / "sanet-lab";
  if (!haveFolder(folder)) return;
  RealPair pair;
  ASSERT_TRUE(findPair(folder, pair)) << folder;
  check(pair, "sanet-lab", 96, 20.0, 90.0);
}

}  // namespace
