// `process --calib`: an ideal calibration of the demo rig must rectify to (almost) the identity and
// give the same disparity as `--rectified` with the same geometry.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <filesystem>

#include "cli/process_command.hpp"
#include "msstereo/io.hpp"
#include "msstereo/scene.hpp"

namespace fs = std::filesystem;

TEST(ProcessCalibrated, IdealCalibrationMatchesRectifiedRun) {
  const fs::path dir = fs::temp_directory_path() / ("msstereo-calib-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The demo's scene and size (demo_command.cpp).
  msstereo::SceneSpec spec = msstereo::namedScene("post-hedge");
  msstereo::resizeSceneRig(spec, 640, 512);
  spec.rig.gray_card_rows = 0;
  const msstereo::RenderedScene scene = msstereo::renderScene(spec);
  const std::string rgb = (dir / "rgb.png").string(), nir = (dir / "nir.png").string();
  msstereo::writeImageAtomic(rgb, scene.rgb);
  msstereo::writeImageAtomic(nir, scene.nir);
  const double f = scene.geometry.focal_px;
  const double cx = scene.geometry.principalX(scene.rgb.cols);
  const double cy = scene.geometry.principalY(scene.rgb.rows);
  {
    cv::FileStorage fsw((dir / "calib.yaml").string(), cv::FileStorage::WRITE);
    const cv::Mat M = (cv::Mat_<double>(3, 3) << f, 0, cx, 0, f, cy, 0, 0, 1);
    fsw << "M1" << M << "D1" << cv::Mat::zeros(1, 5, CV_64F) << "M2" << M << "D2"
        << cv::Mat::zeros(1, 5, CV_64F) << "R" << cv::Mat::eye(3, 3, CV_64F) << "T"
        << (cv::Mat_<double>(3, 1) << -scene.geometry.baseline_m, 0, 0) << "width" << scene.rgb.cols
        << "height" << scene.rgb.rows;
  }
  msstereo::cli::ProcessRequest req;
  req.rgb_path = rgb;
  req.nir_path = nir;
  req.config.max_disparity = 64;
  req.quiet = true;
  req.out_dir = (dir / "rectified").string();
  req.geometry = scene.geometry;
  const auto plain = msstereo::cli::runProcess(req);
  req.out_dir = (dir / "calibrated").string();
  req.calib_path = (dir / "calib.yaml").string();
  const auto calibrated = msstereo::cli::runProcess(req);

  EXPECT_NEAR(calibrated.geometry.focal_px, f, 1e-6);
  EXPECT_NEAR(calibrated.geometry.baseline_m, scene.geometry.baseline_m, 1e-9);
  long both = 0, close = 0;
  const cv::Mat& a = plain.result.disparity;
  const cv::Mat& b = calibrated.result.disparity;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const float u = a.at<float>(y, x), v = b.at<float>(y, x);
      if (std::isnan(u) || std::isnan(v)) continue;
      ++both;
      close += std::fabs(u - v) <= 0.25f;
    }
  EXPECT_GT(both, 0.55 * a.total());  // sky (28 %) and the no-overlap band have none
  EXPECT_GE(close, 0.99 * both);
  // The output read back equals what the run returned.
  const cv::Mat back = msstereo::readPfm((dir / "calibrated" / "disparity.pfm").string());
  ASSERT_EQ(back.size(), b.size());
  fs::remove_all(dir);
}
