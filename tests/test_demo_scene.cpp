// The scene `msstereo demo` renders (the named scene post-hedge at 640x512 without the gray card,
// as demo_command.cpp sets it up): image types, ground truth against closed-form values, classes,
// and views a matcher can work on. The renderer's geometry in general is test_scene_render.cpp's.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>

#include "msstereo/scene.hpp"
#include "msstereo/types.hpp"

namespace {

using msstereo::RenderedScene;
using msstereo::SceneSpec;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

SceneSpec demoSpec(std::uint32_t seed = 1) {
  SceneSpec spec = msstereo::namedScene("post-hedge");
  spec.seed = seed;
  msstereo::resizeSceneRig(spec, 640, 512);
  spec.rig.gray_card_rows = 0;
  return spec;
}

// Rendering takes a fraction of a second; share the scene between tests.
const RenderedScene& demoScene() {
  static const RenderedScene scene = msstereo::renderScene(demoSpec());
  return scene;
}

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type() || !a.isContinuous() || !b.isContinuous())
    return false;
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// Disparity of flat ground seen on row v (the ground frame and pitch of scene.hpp).
double groundDisparity(const SceneSpec& s, double v) {
  const double cy = (s.rig.height - 1) / 2.0, p = s.rig.pitch_deg * kDeg;
  // Camera depth z of the ground point on row v: h = z (c (v - cy) / f + s).
  const double z = s.rig.height_m / (std::cos(p) * (v - cy) / s.rig.focal_px + std::sin(p));
  return s.rig.focal_px * s.rig.baseline_m / z;
}

}  // namespace

TEST(DemoScene, SameSeedGivesIdenticalImages) {
  const RenderedScene a = msstereo::renderScene(demoSpec(7));
  const RenderedScene b = msstereo::renderScene(demoSpec(7));
  EXPECT_TRUE(sameBytes(a.rgb, b.rgb));
  EXPECT_TRUE(sameBytes(a.nir, b.nir));
  EXPECT_TRUE(sameBytes(a.gt_disparity, b.gt_disparity));
  EXPECT_TRUE(sameBytes(a.classes, b.classes));
  const RenderedScene c = msstereo::renderScene(demoSpec(8));
  EXPECT_FALSE(sameBytes(a.rgb, c.rgb));
  EXPECT_FALSE(sameBytes(a.nir, c.nir));
}

TEST(DemoScene, ImageTypesAndGeometry) {
  const RenderedScene& s = demoScene();
  EXPECT_EQ(s.rgb.type(), CV_8UC3);
  EXPECT_EQ(s.nir.type(), CV_8UC1);
  EXPECT_EQ(s.gt_disparity.type(), CV_32FC1);
  EXPECT_EQ(s.classes.type(), CV_8UC1);
  for (const cv::Mat* m : {&s.rgb, &s.nir, &s.gt_disparity, &s.classes})
    EXPECT_EQ(m->size(), cv::Size(640, 512));
  // The rig's 1100 px at 1280 wide, halved with the width.
  EXPECT_DOUBLE_EQ(s.geometry.focal_px, 550.0);
  EXPECT_DOUBLE_EQ(s.geometry.baseline_m, 0.048);
  EXPECT_DOUBLE_EQ(s.geometry.principalX(640), 319.5);
  EXPECT_DOUBLE_EQ(s.geometry.principalY(512), 255.5);
  EXPECT_TRUE(s.geometry.rgb_is_left);
}

TEST(DemoScene, BadSizeIsRefused) {
  SceneSpec spec = demoSpec();
  spec.rig.width = 0;
  EXPECT_THROW(msstereo::renderScene(spec), msstereo::InputError);
  spec = demoSpec();
  spec.rig.focal_px = -1;
  EXPECT_THROW(msstereo::renderScene(spec), msstereo::InputError);
  spec = demoSpec();
  spec.rig.baseline_m = 0;
  EXPECT_THROW(msstereo::renderScene(spec), msstereo::InputError);
}

TEST(DemoScene, BottomRowsAreGroundAtTheClosedFormDisparity) {
  const SceneSpec spec = demoSpec();
  const RenderedScene& s = demoScene();
  int ground = 0, total = 0;
  for (int v = 440; v < 512; v += 3)
    for (int u = 2; u < 640; u += 7) {
      const float d = s.gt_disparity.at<float>(v, u);
      const double expected = groundDisparity(spec, v);
      ASSERT_TRUE(std::isfinite(d)) << u << "," << v;
      // Grass stands on the ground: it can only be nearer.
      EXPECT_GE(d, expected * (1 - 1e-3)) << u << "," << v;
      ++total;
      ground += std::abs(d - expected) < 1e-3 * expected;
    }
  EXPECT_GT(ground, 0.6 * total) << ground << " of " << total << " on the plane";
}

TEST(DemoScene, DisparityRangeFromTheHedgeToTheNearestGround) {
  const SceneSpec spec = demoSpec();
  const RenderedScene& s = demoScene();
  double hedge_z = 0;
  for (const auto& o : spec.objects)
    if (o.kind == msstereo::SceneObject::Kind::kHedge) hedge_z = o.z0;
  ASSERT_GT(hedge_z, 0);
  double lo = 1e9, hi = -1e9;
  for (int y = 0; y < s.gt_disparity.rows; ++y)
    for (int x = 0; x < s.gt_disparity.cols; ++x) {
      const float d = s.gt_disparity.at<float>(y, x);
      if (std::isnan(d)) continue;
      lo = std::min(lo, static_cast<double>(d));
      hi = std::max(hi, static_cast<double>(d));
    }
  const double fb = spec.rig.focal_px * spec.rig.baseline_m;
  // The hedge (1 m deep, with relief) hides everything behind it; its face is in view.
  EXPECT_GT(lo, fb / (hedge_z + 1.5));
  EXPECT_LT(lo, fb / hedge_z);
  // The nearest point is the ground on the bottom row, or a blade standing on it.
  EXPECT_GE(hi, groundDisparity(spec, 511) * (1 - 1e-3));
  EXPECT_LT(hi, 1.2 * groundDisparity(spec, 511));
}

TEST(DemoScene, HasAllThreeClassesAndSkyOnTop) {
  const RenderedScene& s = demoScene();
  int counts[4] = {0, 0, 0, 0};
  for (int y = 0; y < s.classes.rows; ++y)
    for (int x = 0; x < s.classes.cols; ++x) {
      const std::uint8_t c = s.classes.at<std::uint8_t>(y, x);
      ASSERT_LE(c, 3);
      ++counts[c];
      // No gray card: sky and only sky has no disparity.
      EXPECT_EQ(c == msstereo::kClassSky, std::isnan(s.gt_disparity.at<float>(y, x)));
    }
  const int n = s.classes.rows * s.classes.cols;
  EXPECT_EQ(counts[msstereo::kClassUnknown], 0);
  EXPECT_GT(counts[msstereo::kClassVegetation], n / 10);
  EXPECT_GT(counts[msstereo::kClassNonVegetation], n / 100);
  EXPECT_GT(counts[msstereo::kClassSky], n / 20);
  // Sky starts at the top row of every column and never reaches the lower half.
  for (int x = 0; x < s.classes.cols; ++x) {
    EXPECT_EQ(s.classes.at<std::uint8_t>(0, x), msstereo::kClassSky) << "column " << x;
    for (int y = s.classes.rows / 2; y < s.classes.rows; ++y)
      ASSERT_NE(s.classes.at<std::uint8_t>(y, x), msstereo::kClassSky) << x << "," << y;
  }
}

TEST(DemoScene, SkyIsBluish) {
  const RenderedScene& s = demoScene();
  const cv::Vec3b sky = s.rgb.at<cv::Vec3b>(2, 320);
  EXPECT_GT(sky[0], sky[2]);  // BGR: blue above red
  EXPECT_GT(s.nir.at<std::uint8_t>(2, 320), 20);
  EXPECT_LT(s.nir.at<std::uint8_t>(2, 320), 230);
}

TEST(DemoScene, TextureHasLocalContrastInBothBands) {
  const RenderedScene& s = demoScene();
  cv::Mat grey;
  cv::cvtColor(s.rgb, grey, cv::COLOR_BGR2GRAY);
  // Local standard deviation in 7x7 windows, where binary descriptors look.
  auto localStd = [](const cv::Mat& img) {
    cv::Mat f, mean, sq;
    img.convertTo(f, CV_32F);
    cv::blur(f, mean, cv::Size(7, 7));
    cv::blur(f.mul(f), sq, cv::Size(7, 7));
    cv::Mat sd;
    cv::sqrt(cv::max(sq - mean.mul(mean), 0.0), sd);
    return sd;
  };
  const cv::Mat sd_rgb = localStd(grey), sd_nir = localStd(s.nir);
  int n = 0, ok_rgb = 0, ok_nir = 0;
  for (int y = 8; y < s.rgb.rows - 8; y += 2)
    for (int x = 8; x < s.rgb.cols - 8; x += 2) {
      if (s.classes.at<std::uint8_t>(y, x) == msstereo::kClassSky) continue;
      ++n;
      ok_rgb += sd_rgb.at<float>(y, x) > 3.0f;
      ok_nir += sd_nir.at<float>(y, x) > 3.0f;
    }
  ASSERT_GT(n, 0);
  // Three quarters: the hedge's dark gaps and the painted post are smooth in places.
  EXPECT_GT(ok_rgb, 0.75 * n) << ok_rgb << " of " << n;
  EXPECT_GT(ok_nir, 0.75 * n) << ok_nir << " of " << n;
}
