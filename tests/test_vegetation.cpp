// Unit tests of the NDVI computation at matched pixels and of the vegetation classification.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "msstereo/types.hpp"
#include "msstereo/vegetation.hpp"

using msstereo::classifyVegetation;
using msstereo::computeNdvi;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat row(const std::vector<float>& v) {
  cv::Mat m(1, static_cast<int>(v.size()), CV_32FC1);
  for (std::size_t i = 0; i < v.size(); ++i) m.at<float>(0, static_cast<int>(i)) = v[i];
  return m;
}

}  // namespace

TEST(VegetationNdvi, ZeroDisparityByHand) {
  // NIR 0.6, RED 0.2: (0.6 - 0.2) / (0.6 + 0.2) = 0.5; NIR 0.1, RED 0.3: -0.5; equal: 0.
  const cv::Mat red = row({0.2f, 0.3f, 0.4f});
  const cv::Mat nir = row({0.6f, 0.1f, 0.4f});
  const cv::Mat d = row({0.f, 0.f, 0.f});
  for (bool left : {true, false}) {
    const cv::Mat ndvi = computeNdvi(d, red, nir, left, 0.02);
    ASSERT_EQ(ndvi.type(), CV_32FC1);
    ASSERT_EQ(ndvi.size(), d.size());
    EXPECT_NEAR(ndvi.at<float>(0, 0), 0.5f, 1e-6f);
    EXPECT_NEAR(ndvi.at<float>(0, 1), -0.5f, 1e-6f);
    EXPECT_NEAR(ndvi.at<float>(0, 2), 0.f, 1e-6f);
  }
}

TEST(VegetationNdvi, IntegerDisparityPicksTheMatchedNirPixel) {
  const cv::Mat red = row({0.2f, 0.2f, 0.2f, 0.2f, 0.2f});
  const cv::Mat nir = row({0.6f, 0.2f, 0.8f, 0.1f, 1.0f});
  // RGB left: x=3, d=3 -> NIR x=0 (0.6): 0.5. RGB right: x=0, d=2 -> NIR x=2 (0.8): 0.6.
  const cv::Mat d = row({2.f, kNaN, kNaN, 3.f, kNaN});
  const cv::Mat left = computeNdvi(d, red, nir, true, 0.02);
  EXPECT_NEAR(left.at<float>(0, 3), 0.5f, 1e-6f);
  EXPECT_TRUE(std::isnan(left.at<float>(0, 0))) << "x - 2 < 0 is outside the NIR image";
  const cv::Mat right = computeNdvi(d, red, nir, false, 0.02);
  EXPECT_NEAR(right.at<float>(0, 0), 0.6f, 1e-6f);
  EXPECT_TRUE(std::isnan(right.at<float>(0, 3))) << "x + 3 > 4 is outside the NIR image";
}

TEST(VegetationNdvi, SubpixelDisparityInterpolatesLinearly) {
  const cv::Mat red = row({0.2f, 0.2f, 0.2f, 0.2f, 0.2f});
  const cv::Mat nir = row({0.2f, 0.4f, 0.8f, 0.6f, 0.1f});
  // RGB left, x=3, d=1.25: NIR at 1.75 = 0.25*0.4 + 0.75*0.8 = 0.7 -> (0.7-0.2)/(0.9) = 5/9.
  // RGB right, x=1, d=1.5: NIR at 2.5 = 0.5*0.8 + 0.5*0.6 = 0.7 -> 5/9 as well.
  // RGB right, x=0, d=0.25: NIR at 0.25 = 0.75*0.2 + 0.25*0.4 = 0.25 -> 0.05/0.45 = 1/9.
  const cv::Mat d = row({0.25f, 1.5f, kNaN, 1.25f, kNaN});
  const cv::Mat left = computeNdvi(d, red, nir, true, 0.02);
  EXPECT_NEAR(left.at<float>(0, 3), 5.f / 9.f, 1e-5f);
  const cv::Mat right = computeNdvi(d, red, nir, false, 0.02);
  EXPECT_NEAR(right.at<float>(0, 1), 5.f / 9.f, 1e-5f);
  EXPECT_NEAR(right.at<float>(0, 0), 1.f / 9.f, 1e-5f);
  // RGB left, x=0, d=0.25: NIR at -0.25: outside.
  EXPECT_TRUE(std::isnan(left.at<float>(0, 0)));
  // RGB left, x=1, d=1.5: NIR at -0.5: outside.
  EXPECT_TRUE(std::isnan(left.at<float>(0, 1)));
}

TEST(VegetationNdvi, EdgesOfTheNirImage) {
  const cv::Mat red = row({0.2f, 0.2f, 0.2f, 0.2f});
  const cv::Mat nir = row({0.6f, 0.2f, 0.2f, 0.3f});
  // Exactly on the first / last NIR pixel is inside; a hair beyond is outside.
  const cv::Mat left = computeNdvi(row({0.f, 1.f, 2.f, 3.f}), red, nir, true, 0.02);
  EXPECT_NEAR(left.at<float>(0, 3), 0.5f, 1e-6f);  // x=3, d=3 -> NIR x=0
  const cv::Mat right = computeNdvi(row({3.f, 2.1f, 1.f, 0.f}), red, nir, false, 0.02);
  EXPECT_NEAR(right.at<float>(0, 0), 0.2f, 1e-6f);  // x=0, d=3 -> NIR x=3 (0.3)
  EXPECT_TRUE(std::isnan(right.at<float>(0, 1)));   // x=1, d=2.1 -> 3.1
  EXPECT_NEAR(right.at<float>(0, 3), 0.2f, 1e-6f);  // x=3, d=0 -> itself
  const cv::Mat beyond = computeNdvi(row({0.f, 0.f, 0.f, 3.01f}), red, nir, true, 0.02);
  EXPECT_TRUE(std::isnan(beyond.at<float>(0, 3)));
}

TEST(VegetationNdvi, NanDisparityAndLowSignalGiveNan) {
  const cv::Mat red = row({0.2f, 0.005f, 0.015f, 0.2f});
  const cv::Mat nir = row({0.6f, 0.01f, 0.01f, 0.6f});
  const cv::Mat d = row({kNaN, 0.f, 0.f, 0.f});
  const cv::Mat ndvi = computeNdvi(d, red, nir, true, 0.02);
  EXPECT_TRUE(std::isnan(ndvi.at<float>(0, 0))) << "NaN disparity";
  EXPECT_TRUE(std::isnan(ndvi.at<float>(0, 1))) << "NIR + RED = 0.015 < 0.02";
  EXPECT_NEAR(ndvi.at<float>(0, 2), -0.2f, 1e-5f) << "NIR + RED = 0.025 is enough";
  EXPECT_NEAR(ndvi.at<float>(0, 3), 0.5f, 1e-6f);
  // min_signal 0: even black pixels with a tiny signal give a value.
  const cv::Mat any = computeNdvi(d, red, nir, true, 0.0);
  EXPECT_NEAR(any.at<float>(0, 1), (0.01f - 0.005f) / 0.015f, 1e-5f);
}

TEST(VegetationNdvi, TwoDimensionalRowsAreIndependent) {
  cv::Mat red(3, 4, CV_32FC1, cv::Scalar(0.2)), nir(3, 4, CV_32FC1, cv::Scalar(0.2));
  nir.at<float>(1, 0) = 0.6f;  // only row 1 has the bright NIR pixel
  cv::Mat d(3, 4, CV_32FC1, cv::Scalar(2.f));
  const cv::Mat ndvi = computeNdvi(d, red, nir, true, 0.02);
  EXPECT_NEAR(ndvi.at<float>(1, 2), 0.5f, 1e-6f);
  EXPECT_NEAR(ndvi.at<float>(0, 2), 0.f, 1e-6f);
  EXPECT_NEAR(ndvi.at<float>(2, 2), 0.f, 1e-6f);
  EXPECT_TRUE(std::isnan(ndvi.at<float>(1, 1)));
}

TEST(VegetationNdvi, RejectsMismatchedInputs) {
  const cv::Mat a(2, 3, CV_32FC1, cv::Scalar(0.5)), b(2, 4, CV_32FC1, cv::Scalar(0.5));
  EXPECT_ANY_THROW(computeNdvi(a, a, b, true, 0.02));
  const cv::Mat c8(2, 3, CV_8UC1, cv::Scalar(1));
  EXPECT_ANY_THROW(computeNdvi(a, c8, a, true, 0.02));
}

TEST(VegetationClassify, ThresholdsAndSky) {
  // 0.25 is exact in float and double, so "at the threshold" is not blurred by rounding.
  const cv::Mat ndvi = row({0.5f, 0.25f, 0.1f, kNaN, -0.3f, 0.9f, kNaN, 0.26f});
  cv::Mat sky = cv::Mat::zeros(1, 8, CV_8UC1);
  sky.at<std::uint8_t>(0, 5) = 255;
  sky.at<std::uint8_t>(0, 6) = 1;  // any non-zero value is sky, also over a NaN
  const cv::Mat classes = classifyVegetation(ndvi, sky, 0.25);
  ASSERT_EQ(classes.type(), CV_8UC1);
  ASSERT_EQ(classes.size(), ndvi.size());
  const std::vector<int> expected = {msstereo::kClassVegetation,    msstereo::kClassNonVegetation,
                                     msstereo::kClassNonVegetation, msstereo::kClassUnknown,
                                     msstereo::kClassNonVegetation, msstereo::kClassSky,
                                     msstereo::kClassSky,           msstereo::kClassVegetation};
  for (int x = 0; x < 8; ++x) EXPECT_EQ(classes.at<std::uint8_t>(0, x), expected[x]) << "x=" << x;

  // Without a sky mask; a different threshold.
  const cv::Mat no_sky = classifyVegetation(ndvi, cv::Mat(), 0.6);
  const std::vector<int> expected2 = {msstereo::kClassNonVegetation, msstereo::kClassNonVegetation,
                                      msstereo::kClassNonVegetation, msstereo::kClassUnknown,
                                      msstereo::kClassNonVegetation, msstereo::kClassVegetation,
                                      msstereo::kClassUnknown,       msstereo::kClassNonVegetation};
  for (int x = 0; x < 8; ++x) EXPECT_EQ(no_sky.at<std::uint8_t>(0, x), expected2[x]) << "x=" << x;
}

TEST(VegetationClassify, ClassValues) {
  // classes.png stores these numbers; they are part of the file format.
  EXPECT_EQ(msstereo::kClassUnknown, 0);
  EXPECT_EQ(msstereo::kClassVegetation, 1);
  EXPECT_EQ(msstereo::kClassNonVegetation, 2);
  EXPECT_EQ(msstereo::kClassSky, 3);
}
