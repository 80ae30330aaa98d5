#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "msstereo/types.hpp"
#include "msstereo/visualize.hpp"

using msstereo::InputError;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Vec3b turbo(int level) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8UC1), out;
    for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
    cv::applyColorMap(ramp, out, cv::COLORMAP_TURBO);
    return out;
  }();
  return lut.at<cv::Vec3b>(0, level);
}

// Turbo level whose colour is closest to `c`; used to read values back off the scale bar.
int nearestTurboLevel(const cv::Vec3b& c, double* distance = nullptr) {
  int best = 0;
  double best_d = 1e9;
  for (int i = 0; i < 256; ++i) {
    const double d = cv::norm(cv::Vec3d(turbo(i)) - cv::Vec3d(c));
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  if (distance != nullptr) *distance = best_d;
  return best;
}

bool isDark(const cv::Vec3b& c) {
  return c[0] < 100 && c[1] < 100 && c[2] < 100;
}

// Rows of the strip where the middle pixel is a Turbo colour: that is the bar.
int findBarRow(const cv::Mat& picture, int image_rows) {
  for (int y = image_rows; y < picture.rows; ++y) {
    const cv::Vec3b c = picture.at<cv::Vec3b>(y, picture.cols / 2);
    double dist = 0;
    nearestTurboLevel(c, &dist);
    if (dist < 1.0 && c != cv::Vec3b(255, 255, 255)) return y;
  }
  return -1;
}

}  // namespace

TEST(VisualizeDisparity, OutputIsBgrPictureWithStripBelow) {
  const cv::Mat d(40, 64, CV_32FC1, cv::Scalar(10));
  const cv::Mat out = msstereo::colorizeDisparity(d, 64);
  EXPECT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.cols, 64);
  EXPECT_GT(out.rows, 40 + 8) << "a scale bar strip must be appended";
}

TEST(VisualizeDisparity, InvalidPixelsAreBlackValidOnesFollowTurbo) {
  cv::Mat d(3, 17, CV_32FC1, cv::Scalar(32));
  d.at<float>(0, 0) = kNaN;
  d.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  d.at<float>(1, 0) = 0.0f;
  d.at<float>(1, 1) = 64.0f;
  d.at<float>(1, 2) = 500.0f;  // saturates
  d.at<float>(1, 3) = -3.0f;   // saturates at the low end
  d.at<float>(2, 0) = 16.0f;
  const cv::Mat out = msstereo::colorizeDisparity(d, 64);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(out.at<cv::Vec3b>(1, 0), turbo(0));
  EXPECT_EQ(out.at<cv::Vec3b>(1, 1), turbo(255));
  EXPECT_EQ(out.at<cv::Vec3b>(1, 2), turbo(255));
  EXPECT_EQ(out.at<cv::Vec3b>(1, 3), turbo(0));
  EXPECT_EQ(out.at<cv::Vec3b>(2, 0), turbo(64));   // 16/64*255 = 63.75
  EXPECT_EQ(out.at<cv::Vec3b>(0, 5), turbo(128));  // 32/64*255 = 127.5
  EXPECT_NE(turbo(0), cv::Vec3b(0, 0, 0)) << "valid 0 must not look like invalid";
}

TEST(VisualizeDisparity, ScaleBarIsKeyToThePicture) {
  const cv::Mat d(100, 450, CV_32FC1, cv::Scalar(20));
  const cv::Mat out = msstereo::colorizeDisparity(d, 64);
  const int bar = findBarRow(out, d.rows);
  ASSERT_GE(bar, d.rows) << "no colour bar found below the picture";
  // Along the bar, colours run from level 0 to 255 without going back.
  int first = -1, last = -1, previous = -1;
  for (int x = 0; x < out.cols; ++x) {
    double dist = 0;
    const cv::Vec3b c = out.at<cv::Vec3b>(bar, x);
    if (c == cv::Vec3b(255, 255, 255)) continue;
    const int level = nearestTurboLevel(c, &dist);
    ASSERT_LT(dist, 1.0) << "bar pixel at x=" << x << " is not a Turbo colour";
    if (first < 0) first = x;
    last = x;
    EXPECT_GE(level, previous) << "at x=" << x;
    previous = level;
  }
  EXPECT_EQ(nearestTurboLevel(out.at<cv::Vec3b>(bar, first)), 0);
  EXPECT_EQ(nearestTurboLevel(out.at<cv::Vec3b>(bar, last)), 255);
  EXPECT_GT(last - first, out.cols / 2) << "bar should span most of the width";
  // The picture's colour (d = 20 of 64) appears on the bar about 20/64 of the way along.
  const cv::Vec3b pic = out.at<cv::Vec3b>(50, 200);
  int match = -1;
  for (int x = first; x <= last && match < 0; ++x) {
    if (out.at<cv::Vec3b>(bar, x) == pic) match = x;
  }
  ASSERT_GE(match, 0);
  EXPECT_NEAR((match - first) / double(last - first), 20.0 / 64.0, 0.02);
  // There is dark text (tick labels) below the bar at both ends.
  const auto inkNear = [&](int cx) {
    int n = 0;
    for (int y = bar + 1; y < out.rows; ++y) {
      for (int x = std::max(0, cx - 12); x <= std::min(out.cols - 1, cx + 12); ++x) {
        n += isDark(out.at<cv::Vec3b>(y, x));
      }
    }
    return n;
  };
  EXPECT_GT(inkNear(first), 5) << "no label under the start of the bar";
  EXPECT_GT(inkNear(last), 5) << "no label under the end of the bar";
  EXPECT_GT(inkNear((first + last) / 2), 0) << "no label near the middle";
}

TEST(VisualizeDisparity, TinyImagesStillRender) {
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(17, 3)}) {
    const cv::Mat d(size, CV_32FC1, cv::Scalar(3));
    const cv::Mat out = msstereo::colorizeDisparity(d, 10);
    EXPECT_EQ(out.cols, size.width);
    EXPECT_GT(out.rows, size.height);
    EXPECT_EQ(out.at<cv::Vec3b>(0, 0), turbo(77));  // 3/10*255 = 76.5
  }
}

TEST(VisualizeDisparity, RejectsBadInput) {
  EXPECT_THROW(msstereo::colorizeDisparity(cv::Mat(2, 2, CV_8UC1), 10), InputError);
  EXPECT_THROW(msstereo::colorizeDisparity(cv::Mat(), 10), InputError);
  EXPECT_THROW(msstereo::colorizeDisparity(cv::Mat(2, 2, CV_32FC1, cv::Scalar(1)), 0), InputError);
  EXPECT_THROW(msstereo::colorizeDisparity(cv::Mat(2, 2, CV_32FC1, cv::Scalar(1)), kNaN),
               InputError);
}

TEST(VisualizeClasses, ColoursPerClassAndLegendBelow) {
  cv::Mat classes(30, 200, CV_8UC1, cv::Scalar(msstereo::kClassUnknown));
  classes.at<uchar>(0, 0) = msstereo::kClassVegetation;
  classes.at<uchar>(0, 1) = msstereo::kClassNonVegetation;
  classes.at<uchar>(0, 2) = msstereo::kClassSky;
  const cv::Mat out = msstereo::renderClasses(classes);
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.cols, classes.cols);
  ASSERT_GT(out.rows, classes.rows);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 255));
  const cv::Vec3b sky = out.at<cv::Vec3b>(0, 2);
  EXPECT_GT(sky[0], sky[2]) << "sky is light blue";
  EXPECT_GT(sky[1], 150);
  EXPECT_EQ(out.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));
  // Legend: every class colour appears as a swatch in the strip, plus dark text.
  const cv::Mat strip = out.rowRange(classes.rows, out.rows);
  int green = 0, red = 0, blue = 0, dark = 0;
  for (int y = 0; y < strip.rows; ++y) {
    for (int x = 0; x < strip.cols; ++x) {
      const cv::Vec3b c = strip.at<cv::Vec3b>(y, x);
      green += c == cv::Vec3b(0, 255, 0);
      red += c == cv::Vec3b(0, 0, 255);
      blue += c == sky;
      dark += isDark(c);
    }
  }
  EXPECT_GT(green, 10);
  EXPECT_GT(red, 10);
  EXPECT_GT(blue, 10);
  EXPECT_GT(dark, 50);
}

TEST(VisualizeClasses, NarrowMapWrapsLegendAndOnePixelWorks) {
  const cv::Mat narrow(4, 20, CV_8UC1, cv::Scalar(msstereo::kClassVegetation));
  const cv::Mat out = msstereo::renderClasses(narrow);
  EXPECT_EQ(out.cols, 20);
  const cv::Mat wide = msstereo::renderClasses(cv::Mat(4, 600, CV_8UC1, cv::Scalar(0)));
  EXPECT_GT(out.rows - 4, wide.rows - 4) << "wrapped legend needs more lines";
  EXPECT_NO_THROW(msstereo::renderClasses(cv::Mat(1, 1, CV_8UC1, cv::Scalar(2))));
}

TEST(VisualizeClasses, RejectsValuesThatAreNotClasses) {
  EXPECT_THROW(msstereo::renderClasses(cv::Mat(2, 2, CV_8UC1, cv::Scalar(255))), InputError);
  EXPECT_THROW(msstereo::renderClasses(cv::Mat(2, 2, CV_32FC1)), InputError);
}

TEST(VisualizeOverlay, BlendsBlueForVegetationRedForOthers) {
  const cv::Mat rgb(3, 17, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat classes(3, 17, CV_8UC1, cv::Scalar(msstereo::kClassUnknown));
  classes.at<uchar>(1, 1) = msstereo::kClassVegetation;
  classes.at<uchar>(1, 2) = msstereo::kClassNonVegetation;
  classes.at<uchar>(1, 3) = msstereo::kClassSky;
  const cv::Mat out = msstereo::renderOverlay(rgb, classes);
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.size(), rgb.size());
  const cv::Vec3b veg = out.at<cv::Vec3b>(1, 1);
  EXPECT_GT(veg[0], veg[1] + 50) << "vegetation is bluish";
  EXPECT_GT(veg[0], veg[2] + 50);
  // 0.55 * 100 + 0.45 * 255 = 169.75, 0.55 * 100 = 55 (alpha ~0.45, allow a little).
  EXPECT_NEAR(veg[0], 170, 8);
  EXPECT_NEAR(veg[1], 55, 8);
  const cv::Vec3b non = out.at<cv::Vec3b>(1, 2);
  EXPECT_GT(non[2], non[0] + 50) << "non-vegetation is reddish";
  EXPECT_EQ(non[0], non[1]);
  EXPECT_EQ(out.at<cv::Vec3b>(1, 3), cv::Vec3b(100, 100, 100)) << "sky keeps the image";
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(100, 100, 100)) << "unknown keeps the image";
  EXPECT_EQ(rgb.at<cv::Vec3b>(1, 1), cv::Vec3b(100, 100, 100)) << "input is not modified";
}

TEST(VisualizeOverlay, RejectsMismatchedInputs) {
  const cv::Mat rgb(4, 4, CV_8UC3, cv::Scalar(0));
  EXPECT_THROW(msstereo::renderOverlay(rgb, cv::Mat(4, 5, CV_8UC1, cv::Scalar(0))), InputError);
  EXPECT_THROW(msstereo::renderOverlay(rgb, cv::Mat()), InputError);
  EXPECT_THROW(msstereo::renderOverlay(cv::Mat(4, 4, CV_8UC1), cv::Mat(4, 4, CV_8UC1)), InputError);
}

// markObstacles blends only the masked pixels, by tables; the picture must equal the whole-image
// blend it replaced (addWeighted over every pixel, copied where the mask is set), contours
// included, on random odd sizes, colours and masks, and be the input where the mask is empty.
TEST(VisualizeObstacles, MaskedBlendEqualsTheWholeImageBlend) {
  cv::RNG rng(20261223);
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(37, 23), cv::Size(331, 197)}) {
    cv::Mat picture(size, CV_8UC3), noise(size, CV_8UC1), mask;
    rng.fill(picture, cv::RNG::UNIFORM, 0, 256);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    mask = (noise > 200) / 255 * 255;  // 0 or 255, ~22 % set
    cv::Mat expected = picture.clone(), blended;
    cv::addWeighted(picture, 0.35, cv::Mat(size, CV_8UC3, cv::Scalar(0, 255, 255)), 0.65, 0,
                    blended);
    blended.copyTo(expected, mask);
    cv::Mat grown;
    cv::dilate(mask, grown, cv::Mat(), cv::Point(-1, -1), 3);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(grown, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(expected, contours, -1, cv::Scalar(0, 255, 255), 2);
    const cv::Mat out = msstereo::markObstacles(picture, mask);
    ASSERT_EQ(out.type(), CV_8UC3);
    EXPECT_EQ(cv::norm(out, expected, cv::NORM_INF), 0) << size;
    const cv::Mat none = msstereo::markObstacles(picture, cv::Mat::zeros(size, CV_8UC1));
    EXPECT_EQ(cv::norm(none, picture, cv::NORM_INF), 0) << size;
  }
}
