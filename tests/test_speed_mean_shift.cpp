// meanShiftFilter against OpenCV's pyrMeanShiftFiltering: the parallel, vectorised version must
// give the same image bit for bit (so the superpixels, and the disparity, do not change).
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

#include "msstereo/matching.hpp"

namespace {

// Number of bytes where the two differ, and the first position that differs.
void expectSameImage(const cv::Mat& ours, const cv::Mat& theirs, const std::string& what) {
  ASSERT_EQ(ours.type(), theirs.type()) << what;
  ASSERT_EQ(ours.size(), theirs.size()) << what;
  cv::Mat diff;
  cv::absdiff(ours.reshape(1), theirs.reshape(1), diff);
  const int differing = cv::countNonZero(diff);
  if (differing > 0) {
    cv::Point at;
    cv::minMaxLoc(diff, nullptr, nullptr, nullptr, &at);
    ADD_FAILURE() << what << ": " << differing
                  << " channel values differ, largest at x=" << at.x / 3 << " y=" << at.y;
  }
}

cv::Mat reference(const cv::Mat& src, double sp, double sr, int levels) {
  cv::Mat out;
  cv::pyrMeanShiftFiltering(src, out, sp, sr, levels);
  return out;
}

// Random blocks of colour plus noise: flat regions (trajectories that converge), edges (the
// pyramid's refinement mask) and noise (windows with few colour neighbours).
cv::Mat blockyNoise(cv::Size size, int seed) {
  cv::RNG rng(seed);
  cv::Mat img(size, CV_8UC3);
  for (int y = 0; y < size.height; y += 7)
    for (int x = 0; x < size.width; x += 9) {
      const cv::Rect r = cv::Rect(x, y, 9, 7) & cv::Rect(cv::Point(), size);
      img(r).setTo(cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256)));
    }
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  cv::add(img, noise, img);
  return img;
}

TEST(SpeedMeanShift, BitExactOnRandomOddSizes) {
  for (const cv::Size size :
       {cv::Size(37, 23), cv::Size(131, 97), cv::Size(200, 1), cv::Size(3, 64)})
    for (int levels : {0, 1, 2}) {
      const cv::Mat img = blockyNoise(size, size.width * 7 + levels);
      cv::Mat ours;
      msstereo::meanShiftFilter(img, ours, 5.0, 10.0, levels);
      expectSameImage(ours, reference(img, 5.0, 10.0, levels),
                      std::to_string(size.width) + "x" + std::to_string(size.height) + " levels " +
                          std::to_string(levels));
    }
}

TEST(SpeedMeanShift, BitExactForOtherRadii) {
  const cv::Mat img = blockyNoise(cv::Size(97, 61), 3);
  for (const auto& [sp, sr] : std::vector<std::pair<double, double>>{
           {1.0, 3.0}, {2.5, 20.0}, {7.0, 6.5}, {12.0, 40.0}, {20.0, 10.0}, {4.0, 120.0}}) {
    cv::Mat ours;
    msstereo::meanShiftFilter(img, ours, sp, sr, 1);
    expectSameImage(ours, reference(img, sp, sr, 1),
                    "sp " + std::to_string(sp) + " sr " + std::to_string(sr));
  }
}

TEST(SpeedMeanShift, BitExactOnRealImageWithThreads) {
  const std::string path = std::string(MSSTEREO_DATA_DIR) + "/xspectral-warped/epfl-0009/rgb.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no data at " << path;
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  cv::resize(img, img, cv::Size(img.cols / 2 | 1, img.rows / 2 | 1), 0, 0, cv::INTER_AREA);
  const cv::Mat expected = reference(img, 5.0, 10.0, 1);
  const int threads = cv::getNumThreads();
  for (int n : {1, 2, 3}) {
    cv::setNumThreads(n);
    cv::Mat ours;
    msstereo::meanShiftFilter(img, ours, 5.0, 10.0, 1);
    expectSameImage(ours, expected, std::to_string(n) + " threads");
  }
  cv::setNumThreads(threads);
}

}  // namespace
