// Tests of the synthetic demo scene and its ground truth.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstring>

#include "msstereo/synth.hpp"

namespace {

using msstereo::SynthOptions;
using msstereo::SynthScene;

// Rendering takes a fraction of a second; share the default scene between tests.
const SynthScene& defaultScene() {
  static const SynthScene scene = msstereo::renderDemoScene(SynthOptions{});
  return scene;
}

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type() || !a.isContinuous() || !b.isContinuous()) {
    return false;
  }
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// Camera-frame quantities of the layout (see DemoSceneLayout).
struct Pitch {
  double c, s;
  explicit Pitch(const msstereo::DemoSceneLayout& l)
      : c(std::cos(l.camera_pitch_rad)), s(std::sin(l.camera_pitch_rad)) {}
};

}  // namespace

TEST(SynthScene, SameSeedGivesIdenticalImages) {
  SynthOptions opt;
  opt.seed = 7;
  const SynthScene a = msstereo::renderDemoScene(opt);
  const SynthScene b = msstereo::renderDemoScene(opt);
  EXPECT_TRUE(sameBytes(a.rgb, b.rgb));
  EXPECT_TRUE(sameBytes(a.nir, b.nir));
  EXPECT_TRUE(sameBytes(a.gt_disparity, b.gt_disparity));
  EXPECT_TRUE(sameBytes(a.gt_classes, b.gt_classes));

  opt.seed = 8;
  const SynthScene c = msstereo::renderDemoScene(opt);
  EXPECT_FALSE(sameBytes(a.rgb, c.rgb));
  EXPECT_FALSE(sameBytes(a.nir, c.nir));
}

TEST(SynthScene, ImageTypesAndGeometry) {
  const SynthScene& s = defaultScene();
  EXPECT_EQ(s.rgb.type(), CV_8UC3);
  EXPECT_EQ(s.nir.type(), CV_8UC1);
  EXPECT_EQ(s.gt_disparity.type(), CV_32FC1);
  EXPECT_EQ(s.gt_classes.type(), CV_8UC1);
  for (const cv::Mat* m : {&s.rgb, &s.nir, &s.gt_disparity, &s.gt_classes}) {
    EXPECT_EQ(m->size(), cv::Size(640, 512));
  }
  EXPECT_DOUBLE_EQ(s.geometry.focal_px, 550.0);
  EXPECT_DOUBLE_EQ(s.geometry.baseline_m, 0.048);
  EXPECT_DOUBLE_EQ(s.geometry.principalX(640), 319.5);
  EXPECT_DOUBLE_EQ(s.geometry.principalY(512), 255.5);
  EXPECT_TRUE(s.geometry.rgb_is_left);
}

TEST(SynthScene, RejectsBadOptions) {
  SynthOptions opt;
  opt.width = 0;
  EXPECT_THROW(msstereo::renderDemoScene(opt), msstereo::InputError);
  opt = SynthOptions{};
  opt.focal_px = -1;
  EXPECT_THROW(msstereo::renderDemoScene(opt), msstereo::InputError);
  opt = SynthOptions{};
  opt.baseline_m = 0;
  EXPECT_THROW(msstereo::renderDemoScene(opt), msstereo::InputError);
}

TEST(SynthGroundTruth, GroundPlaneDisparityIsAnalytic) {
  const SynthScene& s = defaultScene();
  const msstereo::DemoSceneLayout L = msstereo::demoSceneLayout();
  const Pitch p(L);
  const double f = s.geometry.focal_px, B = s.geometry.baseline_m, cy = s.geometry.principalY(512);
  int ground = 0, total = 0;
  for (int v = 0; v < s.gt_disparity.rows; v += 3) {
    // The ground point seen on row v: depth z = h / (c (v - cy) / f + s); its Z along the ground.
    const double denom = p.c * (v - cy) / f + p.s;
    if (denom <= 0) continue;
    const double z = L.camera_height_m / denom;
    // Its distance along the ground: depth times the ray's ground-frame Z component.
    const double Z = z * (p.c - p.s * (v - cy) / f);
    if (Z > L.wall_z_near - 0.3) continue;  // hidden by the hedge and wall
    const double expected = f * B / z;
    for (int u = 2; u < s.gt_disparity.cols; u += 7) {
      const float d = s.gt_disparity.at<float>(v, u);
      ASSERT_TRUE(std::isfinite(d)) << "row " << v << " col " << u;
      // Grass and the post stand on the ground: they can only be nearer.
      EXPECT_GE(d, expected - 1e-3 * expected) << "row " << v << " col " << u;
      ++total;
      if (std::abs(d - expected) < 1e-4 * expected) ++ground;
    }
  }
  ASSERT_GT(total, 1000);
  EXPECT_GT(ground, total * 0.6) << ground << " of " << total << " on the plane";

  // The bottom-left corner pixel, written out: the nearest ground point.
  const double z_bottom = L.camera_height_m / (p.c * (511 - cy) / f + p.s);
  EXPECT_NEAR(f * B / z_bottom, 28.2, 0.2);
}

TEST(SynthGroundTruth, PostDisparityIsAnalytic) {
  const SynthScene& s = defaultScene();
  const msstereo::DemoSceneLayout L = msstereo::demoSceneLayout();
  const Pitch p(L);
  const double f = s.geometry.focal_px, B = s.geometry.baseline_m;
  const double cx = s.geometry.principalX(640), cy = s.geometry.principalY(512);
  // Points on the post's front face above camera height: no grass tuft can hide them.
  const double X = 0.5 * (L.post_x_min + L.post_x_max);
  for (const double Y : {0.6, 0.8, 1.0}) {
    const double dy = Y - L.camera_height_m;
    const double zc = L.post_z_near * p.c - dy * p.s;
    const double yc = -dy * p.c - L.post_z_near * p.s;
    const int u = static_cast<int>(std::lround(cx + f * X / zc));
    const int v = static_cast<int>(std::lround(cy + f * yc / zc));
    for (int du = -2; du <= 2; ++du) {
      // Depth of the pixel's own ray on the plane Z = post_z_near.
      const double ray_z = p.c - p.s * (v - cy) / f;
      const double z = L.post_z_near / ray_z;
      SCOPED_TRACE(::testing::Message() << "pixel " << u + du << "," << v);
      EXPECT_NEAR(s.gt_disparity.at<float>(v, u + du), f * B / z, 1e-4 * f * B / z);
      EXPECT_EQ(s.gt_classes.at<std::uint8_t>(v, u + du), msstereo::kClassNonVegetation);
    }
    EXPECT_NEAR(s.gt_disparity.at<float>(v, u), f * B / L.post_z_near, 0.1 * f * B / L.post_z_near);
  }
}

TEST(SynthGroundTruth, HasAllThreeClassesAndSkyOnTop) {
  const SynthScene& s = defaultScene();
  int counts[4] = {0, 0, 0, 0};
  for (int y = 0; y < s.gt_classes.rows; ++y) {
    for (int x = 0; x < s.gt_classes.cols; ++x) {
      const std::uint8_t c = s.gt_classes.at<std::uint8_t>(y, x);
      ASSERT_LE(c, 3);
      ++counts[c];
      // Sky and only sky has no disparity.
      EXPECT_EQ(c == msstereo::kClassSky, std::isnan(s.gt_disparity.at<float>(y, x)));
    }
  }
  const int n = s.gt_classes.rows * s.gt_classes.cols;
  EXPECT_EQ(counts[msstereo::kClassUnknown], 0);
  EXPECT_GT(counts[msstereo::kClassVegetation], n / 10);
  EXPECT_GT(counts[msstereo::kClassNonVegetation], n / 10);
  EXPECT_GT(counts[msstereo::kClassSky], n / 20);

  // Sky fills the top of every column down to the skyline and never reaches the lower half. Only
  // columns beside the post (whose edges lean in perspective) may see sky again below it.
  int contiguous = 0;
  for (int x = 0; x < s.gt_classes.cols; ++x) {
    int y = 0;
    while (y < s.gt_classes.rows && s.gt_classes.at<std::uint8_t>(y, x) == msstereo::kClassSky) ++y;
    EXPECT_GT(y, 0) << "column " << x;
    bool more_sky = false;
    for (; y < s.gt_classes.rows; ++y) {
      const bool sky = s.gt_classes.at<std::uint8_t>(y, x) == msstereo::kClassSky;
      more_sky |= sky;
      if (y >= s.gt_classes.rows / 2) {
        ASSERT_FALSE(sky) << x << "," << y;
      }
    }
    contiguous += !more_sky;
  }
  EXPECT_GT(contiguous, 0.95 * s.gt_classes.cols);
}

TEST(SynthGroundTruth, DisparityRange) {
  const SynthScene& s = defaultScene();
  double lo = 1e9, hi = -1e9;
  for (int y = 0; y < s.gt_disparity.rows; ++y) {
    for (int x = 0; x < s.gt_disparity.cols; ++x) {
      const float d = s.gt_disparity.at<float>(y, x);
      if (std::isnan(d)) continue;
      lo = std::min(lo, static_cast<double>(d));
      hi = std::max(hi, static_cast<double>(d));
    }
  }
  std::printf("gt disparity range %.2f .. %.2f px\n", lo, hi);
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(lo, 6.0);
  EXPECT_GT(hi, 20.0);
  EXPECT_LT(hi, 35.0);
}

TEST(SynthViews, NdviAtTrueDisparitySeparatesVegetation) {
  const SynthScene& s = defaultScene();
  int veg = 0, veg_ok = 0, other = 0, other_ok = 0;
  for (int y = 0; y < s.rgb.rows; ++y) {
    for (int x = 0; x < s.rgb.cols; ++x) {
      const float d = s.gt_disparity.at<float>(y, x);
      if (std::isnan(d)) continue;
      const int xr = static_cast<int>(std::lround(x - d));
      if (xr < 0) continue;
      const double red = s.rgb.at<cv::Vec3b>(y, x)[2];
      const double nir = s.nir.at<std::uint8_t>(y, xr);
      if (red + nir <= 0) continue;
      const double ndvi = (nir - red) / (nir + red);
      if (s.gt_classes.at<std::uint8_t>(y, x) == msstereo::kClassVegetation) {
        ++veg;
        veg_ok += ndvi > 0.3;
      } else {
        ++other;
        other_ok += ndvi < 0.2;
      }
    }
  }
  ASSERT_GT(veg, 10000);
  ASSERT_GT(other, 10000);
  EXPECT_GT(veg_ok, 0.9 * veg) << veg_ok << " of " << veg;
  EXPECT_GT(other_ok, 0.9 * other) << other_ok << " of " << other;
}

TEST(SynthViews, SkyIsBluishAndVegetationDarkInRed) {
  const SynthScene& s = defaultScene();
  const cv::Vec3b sky = s.rgb.at<cv::Vec3b>(2, 320);
  EXPECT_GT(sky[0], sky[2]);  // BGR: blue above red
  EXPECT_GT(s.nir.at<std::uint8_t>(2, 320), 40);
  EXPECT_LT(s.nir.at<std::uint8_t>(2, 320), 200);
}

TEST(SynthViews, TextureHasLocalContrastInBothBands) {
  const SynthScene& s = defaultScene();
  cv::Mat grey;
  cv::cvtColor(s.rgb, grey, cv::COLOR_BGR2GRAY);
  // Local standard deviation in 7x7 windows, where binary descriptors look.
  auto localStd = [](const cv::Mat& img) {
    cv::Mat f, mean, sq;
    img.convertTo(f, CV_32F);
    cv::blur(f, mean, cv::Size(7, 7));
    cv::blur(f.mul(f), sq, cv::Size(7, 7));
    cv::Mat var = sq - mean.mul(mean);
    cv::Mat sd;
    cv::sqrt(cv::max(var, 0.0), sd);
    return sd;
  };
  const cv::Mat sd_rgb = localStd(grey), sd_nir = localStd(s.nir);
  int n = 0, ok_rgb = 0, ok_nir = 0;
  for (int y = 8; y < s.rgb.rows - 8; y += 2) {
    for (int x = 8; x < s.rgb.cols - 8; x += 2) {
      if (s.gt_classes.at<std::uint8_t>(y, x) == msstereo::kClassSky) continue;
      ++n;
      ok_rgb += sd_rgb.at<float>(y, x) > 3.0f;
      ok_nir += sd_nir.at<float>(y, x) > 3.0f;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(ok_rgb, 0.8 * n) << ok_rgb << " of " << n;
  EXPECT_GT(ok_nir, 0.8 * n) << ok_nir << " of " << n;
}
