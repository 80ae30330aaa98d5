// Unit tests of the pre-processing stages: sky mask, enhanceImage, Laplace and Robinson edges,
// to8Bit and toGray.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <vector>

#include "msstereo/config.hpp"
#include "msstereo/preprocess.hpp"

using msstereo::computeSkyMask;
using msstereo::EnhanceConfig;
using msstereo::enhanceImage;
using msstereo::laplaceEdges;
using msstereo::robinsonEdges;
using msstereo::SkyConfig;
using msstereo::to8Bit;
using msstereo::toGray;

namespace {

// Bright blue-grey (BGR): OpenCV hue 108, saturation 55, value 230: "bluish" sky.
const cv::Vec3b kSkyColour(230, 200, 180);
// Green vegetation (hue 54, saturation 182) and dark brown soil (value 120 < value_min).
const cv::Vec3b kGreen(40, 140, 60);
const cv::Vec3b kBrown(40, 80, 120);

cv::Mat gray8(int rows, int cols, const std::vector<int>& values) {
  cv::Mat m(rows, cols, CV_8UC1);
  for (int i = 0; i < rows * cols; ++i) m.at<std::uint8_t>(i / cols, i % cols) = values[i];
  return m;
}

void expectU16Equals(const cv::Mat& actual, int rows, int cols, const std::vector<int>& expected) {
  ASSERT_EQ(actual.type(), CV_16UC1);
  ASSERT_EQ(actual.rows, rows);
  ASSERT_EQ(actual.cols, cols);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      EXPECT_EQ(actual.at<std::uint16_t>(y, x), expected[y * cols + x])
          << "at x=" << x << " y=" << y;
}

// Rows [0, band) sky colour; below, green on the left half and brown on the right.
cv::Mat skyScene(int rows, int cols, int band) {
  cv::Mat img(rows, cols, CV_8UC3);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      img.at<cv::Vec3b>(y, x) = y < band ? kSkyColour : (x < cols / 2 ? kGreen : kBrown);
  return img;
}

int countNonZeroRows(const cv::Mat& mask, int y0, int y1) {
  return cv::countNonZero(mask.rowRange(y0, y1));
}

double stddevOf(const cv::Mat& m) {
  cv::Scalar mean, sd;
  cv::meanStdDev(m, mean, sd);
  double s = 0;
  for (int c = 0; c < m.channels(); ++c) s += sd[c];
  return s / m.channels();
}

}  // namespace

// ---- computeSkyMask -------------------------------------------------------------------------

TEST(PreprocessSky, TopBandIsSkyGroundIsNot) {
  const cv::Mat img = skyScene(120, 160, 40);
  const SkyConfig config;
  const cv::Mat sky = computeSkyMask(img, config);
  ASSERT_EQ(sky.type(), CV_8UC1);
  ASSERT_EQ(sky.size(), img.size());
  // Well inside the band: every pixel sky and exactly 255.
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 160; ++x) ASSERT_EQ(sky.at<std::uint8_t>(y, x), 255) << x << "," << y;
  // Well below the band (blur reaches ~2 small pixels = 8 rows): nothing.
  EXPECT_EQ(countNonZeroRows(sky, 48, 120), 0);
  // Only 0 and 255.
  for (int y = 0; y < sky.rows; ++y)
    for (int x = 0; x < sky.cols; ++x) {
      const int v = sky.at<std::uint8_t>(y, x);
      ASSERT_TRUE(v == 0 || v == 255);
    }
}

// A dark gray card across the top rows (as the paper mounts it) hides the sky's connection to the
// top edge: flooding starts below the card, and the card's rows are never sky. Given here as
// first_row; tests/test_sky_mask.cpp has the card found in the image (sky.find_gray_card).
TEST(PreprocessSky, FloodStartsBelowTheGrayCard) {
  cv::Mat img = skyScene(120, 160, 40);
  img.rowRange(0, 10).setTo(cv::Scalar(40, 40, 40));
  SkyConfig config;
  config.find_gray_card = false;
  EXPECT_EQ(countNonZeroRows(computeSkyMask(img, config), 0, 120), 0) << "no sky on the top row";
  const cv::Mat sky = computeSkyMask(img, config, 10);
  EXPECT_EQ(countNonZeroRows(sky, 0, 10), 0) << "the card is not sky";
  for (int y = 18; y < 32; ++y)
    for (int x = 0; x < 160; ++x) ASSERT_EQ(sky.at<std::uint8_t>(y, x), 255) << x << "," << y;
  EXPECT_EQ(countNonZeroRows(sky, 48, 120), 0);
}

// A grey rod 3 px wide standing against the sky vanishes at the mask's 1/4 resolution; the
// full-resolution edge test carves it back out, so an obstacle's top is not called sky.
TEST(PreprocessSky, ThinRodAgainstTheSkyIsNotSky) {
  cv::Mat img = skyScene(120, 160, 40);
  img(cv::Rect(80, 0, 3, 120)).setTo(cv::Scalar(150, 150, 150));
  SkyConfig config;
  config.edge_max = 0;
  config.texture_max = 0;  // the small image's texture test marks the rod's column, too
  EXPECT_GT(cv::countNonZero(computeSkyMask(img, config)(cv::Rect(80, 0, 3, 30))), 60)
      << "without the edge test the rod's top is sky";
  config.edge_max = SkyConfig{}.edge_max;
  const cv::Mat sky = computeSkyMask(img, config);
  EXPECT_EQ(cv::countNonZero(sky(cv::Rect(80, 0, 3, 40))), 0) << "the rod is not sky";
  EXPECT_GT(cv::countNonZero(sky(cv::Rect(0, 0, 60, 30))), 60 * 28) << "the open sky still is";
}

TEST(PreprocessSky, NeverBelowLimit) {
  // The whole image has the sky colour; only the part above never_sky_below may be sky.
  const cv::Mat img(120, 160, CV_8UC3, cv::Scalar(kSkyColour[0], kSkyColour[1], kSkyColour[2]));
  SkyConfig config;
  config.never_sky_below = 0.45;  // row 54
  cv::Mat sky = computeSkyMask(img, config);
  EXPECT_EQ(countNonZeroRows(sky, 54, 120), 0);
  EXPECT_EQ(countNonZeroRows(sky, 0, 48), 48 * 160);

  config.never_sky_below = 0.2;  // row 24
  sky = computeSkyMask(img, config);
  EXPECT_EQ(countNonZeroRows(sky, 24, 120), 0);
  EXPECT_EQ(countNonZeroRows(sky, 0, 20), 20 * 160);

  config.never_sky_below = 0.0;
  sky = computeSkyMask(img, config);
  EXPECT_EQ(cv::countNonZero(sky), 0);
}

TEST(PreprocessSky, DisabledGivesEmptyMask) {
  const cv::Mat img = skyScene(120, 160, 40);
  SkyConfig config;
  config.enabled = false;
  const cv::Mat sky = computeSkyMask(img, config);
  ASSERT_EQ(sky.type(), CV_8UC1);
  ASSERT_EQ(sky.size(), img.size());
  EXPECT_EQ(cv::countNonZero(sky), 0);
}

TEST(PreprocessSky, GreyOvercastIsSky) {
  // Bright grey/white: saturation 0 counts as overcast sky.
  cv::Mat img = skyScene(120, 160, 40);
  img.rowRange(0, 40).setTo(cv::Scalar(210, 210, 210));
  const cv::Mat sky = computeSkyMask(img, SkyConfig{});
  EXPECT_EQ(countNonZeroRows(sky, 0, 32), 32 * 160);
  EXPECT_EQ(countNonZeroRows(sky, 48, 120), 0);
}

TEST(PreprocessSky, SaturatedBlueAndDarkAreNotSky) {
  SkyConfig config;
  config.never_sky_below = 1.0;
  // Strongly saturated blue (a blue object): saturation 255 > blue_saturation_max.
  cv::Mat img(64, 64, CV_8UC3, cv::Scalar(255, 40, 0));
  EXPECT_EQ(cv::countNonZero(computeSkyMask(img, config)), 0);
  // Dark blue-grey: value below value_min.
  img.setTo(cv::Scalar(110, 95, 85));
  EXPECT_EQ(cv::countNonZero(computeSkyMask(img, config)), 0);
}

TEST(PreprocessSky, PatchNotConnectedToTopIsDropped) {
  cv::Mat img = skyScene(160, 160, 40);
  // A blue-grey patch inside the ground, 24 rows below the sky band, above never_sky_below.
  img(cv::Rect(48, 64, 64, 32)).setTo(cv::Scalar(kSkyColour[0], kSkyColour[1], kSkyColour[2]));
  SkyConfig config;
  config.never_sky_below = 0.75;  // row 120
  config.connected_to_top = false;
  cv::Mat sky = computeSkyMask(img, config);
  EXPECT_EQ(cv::countNonZero(sky(cv::Rect(64, 72, 32, 16))), 32 * 16)
      << "patch kept when not required";
  EXPECT_EQ(countNonZeroRows(sky, 0, 32), 32 * 160);

  config.connected_to_top = true;
  sky = computeSkyMask(img, config);
  EXPECT_EQ(countNonZeroRows(sky, 48, 160), 0) << "isolated patch must be dropped";
  EXPECT_EQ(countNonZeroRows(sky, 0, 32), 32 * 160) << "the connected band stays sky";
}

// ---- enhanceImage ---------------------------------------------------------------------------

TEST(PreprocessEnhance, GrayKeepsTypeAndSizeAndRaisesContrast) {
  cv::RNG rng(1234);
  cv::Mat img(256, 192, CV_8UC1);
  rng.fill(img, cv::RNG::UNIFORM, 100, 121);
  const cv::Mat out = enhanceImage(img, EnhanceConfig{});
  ASSERT_EQ(out.type(), CV_8UC1);
  ASSERT_EQ(out.size(), img.size());
  EXPECT_GT(stddevOf(out), 1.5 * stddevOf(img));
}

TEST(PreprocessEnhance, ColourKeepsTypeAndSizeAndRaisesContrast) {
  cv::RNG rng(99);
  cv::Mat img(256, 192, CV_8UC3);
  rng.fill(img, cv::RNG::UNIFORM, 100, 121);
  EnhanceConfig config;
  const cv::Mat out = enhanceImage(img, config);
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.size(), img.size());
  EXPECT_GT(stddevOf(toGray(out)), 1.5 * stddevOf(toGray(img)));

  config.median_kernel = 3;
  const cv::Mat filtered = enhanceImage(img, config);
  ASSERT_EQ(filtered.type(), CV_8UC3);
  ASSERT_EQ(filtered.size(), img.size());
  // The median filter smooths the noise the CLAHE output still has.
  EXPECT_LT(stddevOf(filtered), stddevOf(out));
}

TEST(PreprocessEnhance, RejectsUnsupportedInput) {
  EXPECT_ANY_THROW(enhanceImage(cv::Mat(8, 8, CV_16UC1, cv::Scalar(0)), EnhanceConfig{}));
  EXPECT_ANY_THROW(enhanceImage(cv::Mat(8, 8, CV_8UC4, cv::Scalar(0)), EnhanceConfig{}));
}

// ---- laplaceEdges ---------------------------------------------------------------------------

TEST(PreprocessLaplace, HandComputed3x3) {
  const cv::Mat img = gray8(3, 3, {1, 2, 3, 4, 9, 5, 6, 7, 8});
  // |up + down + left + right - 4 centre| with replicated borders, e.g. corner (0,0):
  // 1 + 4 + 1 + 2 - 4 = 4; centre: 2 + 7 + 4 + 5 - 36 = -18.
  expectU16Equals(laplaceEdges(img), 3, 3, {4, 7, 1, 4, 18, 5, 1, 2, 4});
}

TEST(PreprocessLaplace, HandComputed5x4WithCornerSpike) {
  // 5 wide, 4 high: 255 in the corner, 100 at (3,2).
  const cv::Mat img = gray8(4, 5, {255, 0, 0, 0,   0,  //
                                   0,   0, 0, 0,   0,  //
                                   0,   0, 0, 100, 0,  //
                                   0,   0, 0, 0,   0});
  // Corner: replicated up and left are the spike itself: 255 + 0 + 255 + 0 - 1020 = -510.
  expectU16Equals(laplaceEdges(img), 4, 5, {510, 255, 0,   0,   0,    //
                                            255, 0,   0,   100, 0,    //
                                            0,   0,   100, 400, 100,  //
                                            0,   0,   0,   100, 0});
}

TEST(PreprocessLaplace, MaximumIs1020) {
  cv::Mat img(5, 5, CV_8UC1, cv::Scalar(0));
  img.at<std::uint8_t>(2, 2) = 255;
  const cv::Mat e = laplaceEdges(img);
  EXPECT_EQ(e.at<std::uint16_t>(2, 2), 1020);
  EXPECT_EQ(e.at<std::uint16_t>(1, 2), 255);
  EXPECT_EQ(e.at<std::uint16_t>(1, 1), 0);
}

TEST(PreprocessLaplace, RejectsNonGray) {
  EXPECT_ANY_THROW(laplaceEdges(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0))));
}

// ---- robinsonEdges --------------------------------------------------------------------------

TEST(PreprocessRobinson, HandComputed3x3) {
  const cv::Mat img = gray8(3, 3, {1, 2, 3, 4, 9, 5, 6, 7, 8});
  // Centre: N = (1+4+3)-(6+14+8) = -20, NW = (2+2+4)-(5+7+16) = -20, W = -6, SW = 10 -> 20.
  // Corner (0,0) with replicated rows/columns: NW = (2+1+1)-(2+4+18) = -20 -> 20.
  // Corner (2,2): N = (9+10+5)-(7+16+8) = -7 -> 7.
  expectU16Equals(robinsonEdges(img), 3, 3, {20, 19, 13, 22, 20, 20, 9, 8, 7});
}

TEST(PreprocessRobinson, HandComputed5x4VerticalStep) {
  // Columns 0..1 = 255, 2..4 = 0: at x = 1 and x = 2 the W mask gives 4 * 255 = 1020; the
  // diagonal masks give 765 (smaller). Flat parts give 0, also at the replicated borders.
  const cv::Mat img = gray8(4, 5, {255, 255, 0, 0, 0,  //
                                   255, 255, 0, 0, 0,  //
                                   255, 255, 0, 0, 0,  //
                                   255, 255, 0, 0, 0});
  expectU16Equals(robinsonEdges(img), 4, 5, {0, 1020, 1020, 0, 0,  //
                                             0, 1020, 1020, 0, 0,  //
                                             0, 1020, 1020, 0, 0,  //
                                             0, 1020, 1020, 0, 0});
}

TEST(PreprocessRobinson, HandComputed5x4Diagonal) {
  // A single 100 at x=1, y=1. At (0,0) the replicated window is rows {0,0,1} x cols {0,0,1};
  // only its bottom-right entry is non-zero: N = -100, NW = -200, W = -100, SW = 0 -> 200.
  cv::Mat img(4, 5, CV_8UC1, cv::Scalar(0));
  img.at<std::uint8_t>(1, 1) = 100;
  const cv::Mat e = robinsonEdges(img);
  EXPECT_EQ(e.at<std::uint16_t>(0, 0), 200);
  // (1,1) itself: centre weight is 0 in every mask.
  EXPECT_EQ(e.at<std::uint16_t>(1, 1), 0);
  // x=2, y=1: the pixel is the west neighbour: W = 2*100 = 200.
  EXPECT_EQ(e.at<std::uint16_t>(1, 2), 200);
  // x=1, y=2: the pixel is the north neighbour: N = 200.
  EXPECT_EQ(e.at<std::uint16_t>(2, 1), 200);
  // x=3, y=1: out of reach.
  EXPECT_EQ(e.at<std::uint16_t>(1, 3), 0);
}

TEST(PreprocessRobinson, MatchesBruteForceOverAllEightMasks) {
  using Mask = std::array<std::array<int, 3>, 3>;
  const Mask n = {{{1, 2, 1}, {0, 0, 0}, {-1, -2, -1}}};
  const Mask nw = {{{2, 1, 0}, {1, 0, -1}, {0, -1, -2}}};
  const Mask wm = {{{1, 0, -1}, {2, 0, -2}, {1, 0, -1}}};
  const Mask sw = {{{0, -1, -2}, {1, 0, -1}, {2, 1, 0}}};
  std::vector<Mask> masks = {n, nw, wm, sw};
  for (int k = 0; k < 4; ++k) {
    Mask neg;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) neg[j][i] = -masks[k][j][i];
    masks.push_back(neg);
  }
  ASSERT_EQ(masks.size(), 8u);

  cv::RNG rng(4242);
  cv::Mat img(23, 37, CV_8UC1);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  // Make sure the extremes occur.
  img.at<std::uint8_t>(5, 5) = 255;
  img.at<std::uint8_t>(5, 6) = 0;
  const cv::Mat e = robinsonEdges(img);
  ASSERT_EQ(e.type(), CV_16UC1);
  ASSERT_EQ(e.size(), img.size());
  auto px = [&](int y, int x) {
    return static_cast<int>(
        img.at<std::uint8_t>(std::clamp(y, 0, img.rows - 1), std::clamp(x, 0, img.cols - 1)));
  };
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      int best = std::numeric_limits<int>::min();
      for (const Mask& m : masks) {
        int r = 0;
        for (int j = 0; j < 3; ++j)
          for (int i = 0; i < 3; ++i) r += m[j][i] * px(y + j - 1, x + i - 1);
        best = std::max(best, r);
      }
      ASSERT_EQ(e.at<std::uint16_t>(y, x), best) << "at x=" << x << " y=" << y;
    }
}

TEST(PreprocessLaplace, MatchesBruteForceOnRandomImage) {
  cv::RNG rng(777);
  cv::Mat img(23, 37, CV_8UC1);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat e = laplaceEdges(img);
  auto px = [&](int y, int x) {
    return static_cast<int>(
        img.at<std::uint8_t>(std::clamp(y, 0, img.rows - 1), std::clamp(x, 0, img.cols - 1)));
  };
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const int v = px(y - 1, x) + px(y + 1, x) + px(y, x - 1) + px(y, x + 1) - 4 * px(y, x);
      ASSERT_EQ(e.at<std::uint16_t>(y, x), std::abs(v)) << "at x=" << x << " y=" << y;
    }
}

TEST(PreprocessEdges, SinglePixelImages) {
  const cv::Mat one = gray8(1, 1, {77});
  expectU16Equals(laplaceEdges(one), 1, 1, {0});
  expectU16Equals(robinsonEdges(one), 1, 1, {0});
}

// ---- to8Bit / toGray ------------------------------------------------------------------------

TEST(PreprocessTo8Bit, Scales16BitByFullRange) {
  cv::Mat img16 = (cv::Mat_<std::uint16_t>(1, 4) << 0, 65535, 25700, 257 * 200);
  const cv::Mat out = to8Bit(img16);
  ASSERT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(out.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(out.at<std::uint8_t>(0, 1), 255);
  EXPECT_EQ(out.at<std::uint8_t>(0, 2), 100);
  EXPECT_EQ(out.at<std::uint8_t>(0, 3), 200);
}

TEST(PreprocessTo8Bit, ChannelsAnd8BitPassThrough) {
  cv::Mat c3(2, 3, CV_16UC3, cv::Scalar(65535, 0, 25700));
  cv::Mat out = to8Bit(c3);
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.at<cv::Vec3b>(1, 2), cv::Vec3b(255, 0, 100));

  cv::Mat c4(2, 3, CV_16UC4, cv::Scalar(65535, 0, 25700, 65535));
  out = to8Bit(c4);
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 0, 100));

  cv::Mat g8 = gray8(1, 3, {1, 128, 255});
  out = to8Bit(g8);
  ASSERT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(out != g8), 0);

  EXPECT_THROW(to8Bit(cv::Mat(2, 2, CV_32FC1, cv::Scalar(0))), std::invalid_argument);
}

TEST(PreprocessToGray, LuminanceAndPassThrough) {
  cv::Mat bgr(1, 4, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 0, 0);   // blue: 0.114 * 255 = 29.07
  bgr.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 255, 0);   // green: 0.587 * 255 = 149.7
  bgr.at<cv::Vec3b>(0, 2) = cv::Vec3b(0, 0, 255);   // red: 0.299 * 255 = 76.2
  bgr.at<cv::Vec3b>(0, 3) = cv::Vec3b(90, 90, 90);  // grey stays grey
  const cv::Mat g = toGray(bgr);
  ASSERT_EQ(g.type(), CV_8UC1);
  ASSERT_EQ(g.size(), bgr.size());
  EXPECT_EQ(g.at<std::uint8_t>(0, 0), 29);
  EXPECT_EQ(g.at<std::uint8_t>(0, 1), 150);
  EXPECT_EQ(g.at<std::uint8_t>(0, 2), 76);
  EXPECT_EQ(g.at<std::uint8_t>(0, 3), 90);

  const cv::Mat one = gray8(2, 2, {1, 2, 3, 4});
  const cv::Mat same = toGray(one);
  ASSERT_EQ(same.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(same != one), 0);
}
