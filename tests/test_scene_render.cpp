// Scene simulator: geometry of the ground truth against closed-form values, NDVI of the rendered
// views against the material reflectances, determinism, calibration and lens model, bad specs.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <vector>

#include "msstereo/calibration.hpp"
#include "msstereo/scene.hpp"
#include "test_support.hpp"

namespace {

using msstereo::RenderedScene;
using msstereo::SceneMaterial;
using msstereo::SceneObject;
using msstereo::SceneSpec;

constexpr double kDeg = M_PI / 180.0;
using msstereo::kObjectIdFirst;
using msstereo::kObjectIdGround;

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type() || !a.isContinuous() || !b.isContinuous()) {
    return false;
  }
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// A scene of known shapes: sloped bare ground, a box whose front face is the plane Z = 2, the 8 mm
// rod at 1.2 m, no grass, no hedge.
SceneSpec geometryScene() {
  SceneSpec s;
  s.name = "geometry";
  s.rig.width = 640;
  s.rig.height = 512;
  s.rig.focal_px = 1100.0;  // full focal length on a crop: the rod stays ~9 px wide
  s.ground_slope = 0.05;
  s.ground_cross_slope = 0.02;
  SceneObject box;
  box.kind = SceneObject::Kind::kBox;
  box.material = SceneMaterial::kConcrete;
  box.x0 = 0.15, box.x1 = 0.45, box.z0 = 2.0, box.z1 = 2.3, box.height = 1.2;
  s.objects.push_back(box);
  SceneObject rod;
  rod.kind = SceneObject::Kind::kCylinder;
  rod.material = SceneMaterial::kGalvanisedSteel;
  rod.x = -0.1, rod.z = 1.2, rod.radius = 0.004, rod.height = 1.5, rod.thin = true;
  s.objects.push_back(rod);
  return s;
}

// The camera ray of pixel (u, v) in the ground frame, scaled to unit camera depth.
struct Ray {
  double x, y, z;
};
Ray pixelRay(const SceneSpec& s, double u, double v) {
  const double p = s.rig.pitch_deg * kDeg, c = std::cos(p), sn = std::sin(p);
  const double xn = (u - 0.5 * (s.rig.width - 1)) / s.rig.focal_px;
  const double yn = (v - 0.5 * (s.rig.height - 1)) / s.rig.focal_px;
  return {xn, -c * yn - sn, -sn * yn + c};
}

const RenderedScene& geometryRender() {
  static const RenderedScene r = msstereo::renderScene(geometryScene());
  return r;
}

class SceneFiles : public msstereo::test::TempDirTest {};

}  // namespace

TEST(SceneGeometry, SlopedGroundDisparityIsAnalytic) {
  const SceneSpec s = geometryScene();
  const RenderedScene& r = geometryRender();
  const double fb = s.rig.focal_px * s.rig.baseline_m, h = s.rig.height_m;
  long checked = 0;
  for (int v = s.rig.gray_card_rows; v < s.rig.height; v += 3) {
    for (int u = 0; u < s.rig.width; u += 5) {
      if (r.object_ids.at<std::uint16_t>(v, u) != kObjectIdGround) continue;
      // Ray from (0, h, 0) meets Y = slope Z + cross X at depth h / (slope dz + cross dx - dy).
      const Ray d = pixelRay(s, u, v);
      const double z = h / (s.ground_slope * d.z + s.ground_cross_slope * d.x - d.y);
      ASSERT_GT(z, 0);
      ASSERT_NEAR(r.gt_disparity.at<float>(v, u), fb / z, 1e-4 * fb / z) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
  // Bottom row, written out: yn = 255.5 / 1100 = 0.2323; dy = -(cos 6 deg yn + sin 6 deg) =
  // -0.3356, dz = cos 6 deg - sin 6 deg yn = 0.9702; z = 0.5 / (0.05 dz - dy) = 1.3026 m;
  // d = 1100 * 0.048 / z = 40.53 px.
  EXPECT_NEAR(r.gt_disparity.at<float>(511, 320), 40.53, 0.05);
}

TEST(SceneGeometry, BoxFacePlaneDisparityIsAnalytic) {
  const SceneSpec s = geometryScene();
  const RenderedScene& r = geometryRender();
  const double fb = s.rig.focal_px * s.rig.baseline_m;
  long front = 0, box = 0;
  for (int v = s.rig.gray_card_rows; v < s.rig.height; ++v) {
    for (int u = 0; u < s.rig.width; ++u) {
      if (r.object_ids.at<std::uint16_t>(v, u) != kObjectIdFirst) continue;
      ++box;
      const Ray d = pixelRay(s, u, v);
      const double z = 2.0 / d.z;  // plane Z = 2 seen from Z = 0
      front += std::abs(r.gt_disparity.at<float>(v, u) - fb / z) < 1e-4 * fb / z;
      EXPECT_EQ(r.classes.at<std::uint8_t>(v, u), msstereo::kClassNonVegetation);
    }
  }
  ASSERT_GT(box, 20000);
  // The box sits right of the rig: only its left side face (a sliver) is seen besides the front.
  EXPECT_GT(front, 0.93 * box) << front << " of " << box;
}

TEST(SceneGeometry, RodDisparityMatchesFocalTimesBaselineOverDepth) {
  const SceneSpec s = geometryScene();
  const RenderedScene& r = geometryRender();
  const double fb = s.rig.focal_px * s.rig.baseline_m;
  const SceneObject& rod = s.objects[1];
  const double p = s.rig.pitch_deg * kDeg;
  long pixels = 0;
  for (int v = s.rig.gray_card_rows; v < s.rig.height; ++v) {
    int width = 0;
    for (int u = 0; u < s.rig.width; ++u) {
      if (r.object_ids.at<std::uint16_t>(v, u) != kObjectIdFirst + 1) continue;
      ++width, ++pixels;
      EXPECT_EQ(r.thin_mask.at<std::uint8_t>(v, u), 255);
      // Back-project with z = f B / d: the point must lie on the rod's surface.
      const double z = fb / r.gt_disparity.at<float>(v, u);
      const Ray d = pixelRay(s, u, v);
      const double px = d.x * z, pz = d.z * z;
      EXPECT_NEAR(std::hypot(px - rod.x, pz - rod.z), rod.radius, 1e-5) << u << "," << v;
      // And near the axis depth: z_axis = Z cos(pitch) - (Y - h) sin(pitch).
      const double y = s.rig.height_m + d.y * z;
      const double z_axis = rod.z * std::cos(p) - (y - s.rig.height_m) * std::sin(p);
      EXPECT_NEAR(r.gt_disparity.at<float>(v, u), fb / z_axis, 0.01 * fb / z_axis);
    }
    if (v == 200) {
      // About f * 8 mm / z pixels wide.
      const double z = rod.z * std::cos(p);
      EXPECT_NEAR(width, s.rig.focal_px * 2 * rod.radius / z, 1.5);
    }
  }
  EXPECT_GT(pixels, 2000);
  EXPECT_EQ(cv::countNonZero(r.thin_mask), pixels);
}

TEST(SceneGeometry, OcclusionMaskMarksTheBandBehindTheRod) {
  const RenderedScene& r = geometryRender();
  // The right camera sees the background left of the rod from behind it: pixels just left of the
  // rod in the left view are occluded; the rod itself is not.
  const int v = 200;
  int rod_left = -1;
  for (int u = 0; u < r.object_ids.cols; ++u)
    if (r.object_ids.at<std::uint16_t>(v, u) == kObjectIdFirst + 1) {
      rod_left = u;
      break;
    }
  ASSERT_GT(rod_left, 80);
  int rod_width = 0;
  while (r.object_ids.at<std::uint16_t>(v, rod_left + rod_width) == kObjectIdFirst + 1) ++rod_width;
  EXPECT_EQ(r.occlusion.at<std::uint8_t>(v, rod_left + rod_width / 2), 0);
  // The right camera sees the rod (disparity d_rod) in front of the background (d_bg) at
  // x - d_rod: the background pixels that map there lie d_rod - d_bg to the left of the rod.
  const double d_rod = r.gt_disparity.at<float>(v, rod_left + rod_width / 2);
  const double d_bg = r.gt_disparity.at<float>(v, rod_left - 3);
  const int shadow = rod_left - static_cast<int>(std::lround(d_rod - d_bg));
  int occluded = 0;
  for (int u = shadow; u < shadow + rod_width; ++u)
    occluded += r.occlusion.at<std::uint8_t>(v, u) != 0;
  EXPECT_GE(occluded, rod_width - 2) << "band at " << shadow << " of width " << rod_width;
  for (int u = shadow + rod_width + 2; u < rod_left; ++u)
    EXPECT_EQ(r.occlusion.at<std::uint8_t>(v, u), 0) << u;
  // The left border (no overlap) is out of the right view.
  EXPECT_EQ(r.occlusion.at<std::uint8_t>(v, 0), 255);
  EXPECT_EQ(r.occlusion.at<std::uint8_t>(v, r.occlusion.cols / 2), 0);
}

TEST(SceneViews, NdviAtTrueDisparitySeparatesMaterialsAsTheirReflectances) {
  // Reflectance from the views: both bands divided by the gray card's value (same 18 % in every
  // band), NIR sampled at x - d.
  std::map<int, std::vector<double>> ndvi;
  for (const char* name : {"tall-vegetation", "trunk-grass"}) {
    SceneSpec s = msstereo::namedScene(name);
    msstereo::resizeSceneRig(s, 640, 512);
    const RenderedScene r = msstereo::renderScene(s);
    ASSERT_EQ(r.nir.type(), CV_8UC1);
    double card_red = 0, card_nir = 0;
    const int card_rows = s.rig.gray_card_rows;
    ASSERT_GT(card_rows, 4);
    const cv::Rect card(100, 2, 440, card_rows - 4);
    cv::Mat red;
    cv::extractChannel(r.rgb, red, 2);
    card_red = cv::mean(red(card))[0];
    card_nir = cv::mean(r.nir(card))[0];
    for (int y = card_rows; y < r.rgb.rows; ++y)
      for (int x = 0; x < r.rgb.cols; ++x) {
        const float d = r.gt_disparity.at<float>(y, x);
        if (std::isnan(d) || r.occlusion.at<std::uint8_t>(y, x)) continue;
        const double xr = x - d;
        const int x0 = static_cast<int>(std::floor(xr));
        if (x0 < 0 || x0 + 1 >= r.rgb.cols) continue;
        const double a = xr - x0;
        const double n =
            ((1 - a) * r.nir.at<std::uint8_t>(y, x0) + a * r.nir.at<std::uint8_t>(y, x0 + 1)) /
            card_nir;
        const double rd = r.rgb.at<cv::Vec3b>(y, x)[2] / card_red;
        if (n + rd < 0.05) continue;  // deep shadow: too dark to tell
        ndvi[r.materials.at<std::uint8_t>(y, x)].push_back((n - rd) / (n + rd));
      }
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  for (const SceneMaterial m :
       {SceneMaterial::kGrass, SceneMaterial::kDryGrass, SceneMaterial::kBlossom,
        SceneMaterial::kHedge, SceneMaterial::kLawn, SceneMaterial::kSoil,
        SceneMaterial::kMossyBark}) {
    const auto& v = ndvi[static_cast<int>(m)];
    ASSERT_GT(v.size(), 200u) << msstereo::materialName(m);
    const double expected = msstereo::materialReflectance(m).ndvi();
    const double got = median(v);
    std::printf("%-12s NDVI %.3f (reflectance %.3f, %zu px)\n", msstereo::materialName(m), got,
                expected, v.size());
    EXPECT_NEAR(got, expected, 0.08) << msstereo::materialName(m);
    // The classes the threshold 0.2 separates: green plants above, dry grass, blossoms, soil and
    // bark below.
    const bool green =
        m == SceneMaterial::kGrass || m == SceneMaterial::kHedge || m == SceneMaterial::kLawn;
    if (green) {
      EXPECT_GT(got, 0.5) << msstereo::materialName(m);
    } else {
      EXPECT_LT(got, 0.2) << msstereo::materialName(m);
    }
  }
}

TEST(SceneDeterminism, SameSeedSameBytesOtherSeedOtherImages) {
  SceneSpec s = msstereo::namedScene("tall-grass-occlusion");
  msstereo::resizeSceneRig(s, 320, 256);
  const RenderedScene a = msstereo::renderScene(s);
  const RenderedScene b = msstereo::renderScene(s);
  for (const auto& [x, y] : {std::pair{&a.rgb, &b.rgb},
                             {&a.nir, &b.nir},
                             {&a.gt_disparity, &b.gt_disparity},
                             {&a.occlusion, &b.occlusion},
                             {&a.classes, &b.classes},
                             {&a.object_ids, &b.object_ids},
                             {&a.materials, &b.materials},
                             {&a.thin_mask, &b.thin_mask}}) {
    EXPECT_TRUE(sameBytes(*x, *y));
  }
  s.seed = 2;
  const RenderedScene c = msstereo::renderScene(s);
  EXPECT_FALSE(sameBytes(a.rgb, c.rgb));
  EXPECT_FALSE(sameBytes(a.gt_disparity, c.gt_disparity));  // grass moves with the seed
}

TEST(SceneSensor, SixteenBitNirVignettingAndExposure) {
  SceneSpec s = msstereo::namedScene("post-hedge");
  msstereo::resizeSceneRig(s, 320, 256);
  s.rig.noise_rgb = s.rig.noise_nir = s.rig.shot_noise = 0;
  const RenderedScene plain = msstereo::renderScene(s);
  s.rig.nir_bits = 16;
  const RenderedScene deep = msstereo::renderScene(s);
  ASSERT_EQ(deep.nir.type(), CV_16UC1);
  cv::Mat back;
  deep.nir.convertTo(back, CV_8U, 1.0 / 257.0);
  cv::Mat diff;
  cv::absdiff(back, plain.nir, diff);
  double worst = 0;
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_LE(worst, 1.0);
  s.rig.nir_bits = 8;
  s.rig.vignetting = 0.4;
  const RenderedScene vig = msstereo::renderScene(s);
  // Corners lose up to 40 %, the centre nothing.
  const cv::Rect corner(0, 200, 30, 30), centre(145, 150, 30, 30);
  EXPECT_LT(cv::mean(vig.nir(corner))[0], 0.8 * cv::mean(plain.nir(corner))[0]);
  EXPECT_NEAR(cv::mean(vig.nir(centre))[0], cv::mean(plain.nir(centre))[0], 2.0);
  s.rig.vignetting = 0;
  s.rig.exposure_nir *= 0.5;
  const RenderedScene dim = msstereo::renderScene(s);
  EXPECT_NEAR(cv::mean(dim.nir)[0], 0.5 * cv::mean(plain.nir)[0], 1.5);
  EXPECT_TRUE(sameBytes(dim.rgb, plain.rgb));
}

TEST_F(SceneFiles, DistortedViewsUndistortToTheIdealOnesWithTheWrittenCalibration) {
  SceneSpec s = msstereo::namedScene("post-hedge");
  msstereo::resizeSceneRig(s, 320, 256);
  s.rig.noise_rgb = s.rig.noise_nir = s.rig.shot_noise = 0;
  const RenderedScene ideal = msstereo::renderScene(s);
  s.rig.k1 = -0.12;
  s.rig.k2 = 0.03;
  const RenderedScene lens = msstereo::renderScene(s);
  // Ground truth stays in the ideal view.
  EXPECT_TRUE(sameBytes(ideal.gt_disparity, lens.gt_disparity));

  const std::string path = this->path("calib.yaml");
  {
    std::ofstream f(path);
    f << msstereo::calibrationYaml(lens);
  }
  const msstereo::StereoCalibration c = msstereo::loadStereoCalibration(path);
  EXPECT_EQ(c.image_size, cv::Size(320, 256));
  EXPECT_NEAR(c.D1.at<double>(0, 0), -0.12, 1e-12);
  EXPECT_NEAR(c.T.at<double>(0, 0), -s.rig.baseline_m, 1e-12);
  cv::Mat undistorted;
  cv::undistort(lens.rgb, undistorted, c.M1, c.D1, c.M1);
  const cv::Rect inner(30, 60, 260, 170);
  cv::Mat d_raw, d_fixed;
  cv::absdiff(lens.rgb(inner), ideal.rgb(inner), d_raw);
  cv::absdiff(undistorted(inner), ideal.rgb(inner), d_fixed);
  const double raw = cv::mean(d_raw)[0], fixed = cv::mean(d_fixed)[0];
  std::printf("mean |distorted - ideal| %.1f DN, after cv::undistort %.1f DN\n", raw, fixed);
  EXPECT_LT(fixed, 0.5 * raw);
  EXPECT_LT(fixed, 6.0);
}

TEST_F(SceneFiles, YamlRoundTripsExactly) {
  for (const std::string& name : msstereo::namedSceneNames()) {
    const SceneSpec s = msstereo::namedScene(name);
    const std::string path = this->path(name + ".yaml");
    {
      std::ofstream f(path);
      f << msstereo::sceneSpecYaml(s);
    }
    const SceneSpec back = msstereo::loadSceneSpec(path);
    EXPECT_EQ(msstereo::sceneSpecYaml(back), msstereo::sceneSpecYaml(s)) << name;
  }
}

TEST_F(SceneFiles, BadEntriesAreNamed) {
  auto expectError = [&](const std::string& text, const std::string& needle) {
    const std::string path = this->path("bad.yaml");
    {
      std::ofstream f(path);
      f << text;
    }
    try {
      (void)msstereo::loadSceneSpec(path);
      ADD_FAILURE() << "no error for: " << text;
    } catch (const msstereo::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
  };
  expectError("rig: {widht: 640}\n", "widht");
  expectError("rig: {width: many}\n", "rig.width");
  expectError("rig: {focal_px: -3}\n", "rig.focal_px");
  expectError("objects:\n  - {type: cone}\n", "objects[0].type");
  expectError("objects:\n  - {type: box, material: cheese, x1: 1, z1: 1, height: 1}\n", "cheese");
  expectError("grass:\n  - {x1: 1, z1: 1, density: 1e9}\n", "density");
  expectError("rig: [1, 2\n", "not valid YAML");
  EXPECT_THROW(msstereo::namedScene("no-such-scene"), msstereo::InputError);
}
