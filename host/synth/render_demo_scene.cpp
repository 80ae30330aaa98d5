// Ray-cast rendering of the demo scene: every pixel of each view casts its own ray, so the two
// views are exact rectified projections of one 3-D scene and the ground truth is exact too.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "msstereo/synth.hpp"
#include "synth/materials.hpp"
#include "synth/ray_geometry.hpp"
#include "synth/value_noise.hpp"

namespace msstereo {
namespace {

using synth::Spectrum;

using synth::axisNormal;
using synth::Box;
using synth::cross;
using synth::dot;
using synth::hitBox;
using synth::length;
using synth::normalized;
using synth::Vec3;

// Sensor model: white level of a sun-lit white surface in digital numbers, per-camera gains
// (the NIR camera is a little less sensitive) and read noise.
constexpr double kWhiteLevel = 380.0;
constexpr double kGainRgb = 1.0;
constexpr double kGainNir = 0.92;
constexpr double kNoiseRgb = 1.2;
constexpr double kNoiseNir = 1.5;
constexpr double kAmbient = 0.35;

// Ground-frame axes (X right, Y up, Z forward); rays are scaled so their camera-z component is 1,
// which makes the ray parameter t equal to the camera depth z.
struct Camera {
  Vec3 centre, ex, ey, ez;  // camera x (right), y (down), z (forward) in the ground frame
  double f = 1, cx = 0, cy = 0;

  Vec3 ray(double u, double v) const { return ex * ((u - cx) / f) + ey * ((v - cy) / f) + ez; }
  cv::Point2d project(Vec3 p) const {
    const Vec3 q = p - centre;
    const double z = dot(q, ez);
    return {cx + f * dot(q, ex) / z, cy + f * dot(q, ey) / z};
  }
};

struct Blade {
  Vec3 v0, e1, e2;  // base corner and the edges to the other base corner and to the tip
  float tone = 0, length = 0, shade = 1;
  std::uint32_t seed = 0;
};

// A blade's pixel bounding box in one view.
struct Span {
  int x0, x1, y0, y1;
};

struct Scene {
  DemoSceneLayout layout;
  std::uint32_t seed = 1;
  Vec3 sun;
  Box post, wall;
  std::vector<Blade> blades;
};

struct Sample {
  Spectrum radiance;
  double depth = std::numeric_limits<double>::infinity();
  PixelClass cls = kClassSky;
};

double lambert(const Scene& s, Vec3 n) {
  return kAmbient + (1.0 - kAmbient) * std::max(0.0, dot(n, s.sun));
}

// Size of one pixel on a surface at depth t seen at incidence cosine `cosine`; the square root
// splits the foreshortening between the two image axes.
float footprint(double t, double f, double cosine) {
  return static_cast<float>(t / f / std::sqrt(std::max(cosine, 0.05)));
}

// Face coordinates of a box face: across the face and up (or along z for a top face).
void faceUv(const Box& b, Vec3 p, int axis, float& u, float& v) {
  if (axis == 0) {
    u = static_cast<float>(p.z - b.lo.z);
    v = static_cast<float>(p.y);
  } else if (axis == 2) {
    u = static_cast<float>(p.x - b.lo.x);
    v = static_cast<float>(p.y);
  } else {
    u = static_cast<float>(p.x - b.lo.x);
    v = static_cast<float>(p.z - b.lo.z);
  }
}

// Everything except the grass tufts: ground, post, wall, hedge, sky.
Sample castBase(const Scene& s, const Camera& cam, Vec3 d) {
  const DemoSceneLayout& L = s.layout;
  const Vec3 o = cam.centre;
  enum { kNone, kGround, kHedge, kPost, kWall } what = kNone;
  double best = std::numeric_limits<double>::infinity();
  int axis = 0;
  double sign = 0;

  if (d.y < 0) {
    best = -o.y / d.y;
    what = kGround;
  }
  if (d.z > 0) {
    const double t = (L.hedge_z_m - o.z) / d.z;
    if (t < best) {
      const Vec3 p = o + d * t;
      if (p.y >= 0 && p.y <= synth::hedgeTop(static_cast<float>(p.x),
                                             static_cast<float>(L.hedge_height_m), s.seed)) {
        best = t;
        what = kHedge;
      }
    }
  }
  double t;
  int a;
  double sg;
  if (hitBox(s.post, o, d, t, a, sg) && t < best) {
    best = t, what = kPost, axis = a, sign = sg;
  }
  if (hitBox(s.wall, o, d, t, a, sg) && t < best) {
    best = t, what = kWall, axis = a, sign = sg;
  }

  Sample out;
  const double dl = length(d);
  if (what == kNone) {
    out.radiance = synth::skyRadiance(static_cast<float>(d.x / dl), static_cast<float>(d.y / dl),
                                      static_cast<float>(d.z / dl), s.seed);
    return out;
  }
  out.depth = best;
  out.cls = kClassNonVegetation;
  const Vec3 p = o + d * best;
  switch (what) {
    case kGround: {
      const float fp = footprint(best, cam.f, -d.y / dl);
      const synth::SurfaceSample m =
          synth::groundMaterial(static_cast<float>(p.x), static_cast<float>(p.z), fp, s.seed);
      out.radiance = m.albedo * static_cast<float>(lambert(s, {0, 1, 0}));
      out.cls = m.cls;
      break;
    }
    case kHedge: {
      const float fp = footprint(best, cam.f, d.z / dl);
      // Leaves face every way: shade with the mean of a diffuse hemisphere instead of the plane.
      out.radiance =
          synth::hedgeMaterial(static_cast<float>(p.x), static_cast<float>(p.y), fp, s.seed) * 0.8f;
      out.cls = kClassVegetation;
      break;
    }
    case kPost:
    case kWall: {
      const Box& b = what == kPost ? s.post : s.wall;
      const Vec3 n = axisNormal(axis, sign);
      const float fp = footprint(best, cam.f, std::abs(dot(n, d)) / dl);
      float u, v;
      faceUv(b, p, axis, u, v);
      const Spectrum albedo = what == kPost ? synth::postMaterial(u, v, fp, s.seed)
                                            : synth::wallMaterial(u, v, fp, s.seed);
      out.radiance = albedo * static_cast<float>(lambert(s, n));
      break;
    }
    default:
      break;
  }
  return out;
}

bool hitBlade(const Blade& b, Vec3 o, Vec3 d, double& t, double& along) {
  double u;
  return synth::hitTriangle(b.v0, b.e1, b.e2, o, d, t, u, along);
}

Scene buildScene(const SynthOptions& opt) {
  Scene s;
  s.layout = demoSceneLayout();
  s.seed = synth::mixBits(opt.seed ^ 0xa0761d65u);
  const DemoSceneLayout& L = s.layout;
  s.sun = normalized({0.4, 0.8, -0.45});
  s.post = {{L.post_x_min, 0, L.post_z_near}, {L.post_x_max, L.post_height_m, L.post_z_far}};
  s.wall = {{L.wall_x_min, 0, L.wall_z_near}, {L.wall_x_max, L.wall_height_m, L.wall_z_far}};

  synth::SplitMix rng(0x51ed270b27a3ddafull ^ (static_cast<std::uint64_t>(opt.seed) << 17));
  const double half_fov = 0.5 * opt.width / opt.focal_px;
  constexpr int kTufts = 34;
  for (int i = 0; i < kTufts; ++i) {
    double x = 0, z = 0, radius = 0;
    bool placed = false;
    for (int attempt = 0; attempt < 50 && !placed; ++attempt) {
      z = rng.uniform(L.tuft_z_min, L.tuft_z_max);
      x = rng.uniform(-0.95, 0.95) * half_fov * z;
      radius = rng.uniform(0.05, 0.13);
      // Keep the post free of grass so its face stays a clean analytic plane.
      const double gx = std::max({L.post_x_min - x, 0.0, x - L.post_x_max});
      const double gz = std::max({L.post_z_near - z, 0.0, z - L.post_z_far});
      placed = std::hypot(gx, gz) > radius + 0.12;
    }
    if (!placed) continue;
    const int blades = 22 + static_cast<int>(rng.next() % 20);
    for (int k = 0; k < blades; ++k) {
      const double r = radius * std::sqrt(rng.uniform()), phi = rng.uniform(0, 2 * M_PI);
      const Vec3 base{x + r * std::cos(phi), -0.01, z + r * std::sin(phi)};
      const double height = L.tuft_height_max_m * rng.uniform(0.35, 1.0);
      const double lean_dir = rng.uniform(0, 2 * M_PI);
      const double lean = height * rng.uniform(0.05, 0.45);
      const double width = rng.uniform(0.007, 0.015);
      // Blades roughly face the cameras; edge-on blades would vanish into slivers.
      const double facing = rng.uniform(-1.0, 1.0);
      const Vec3 half_edge{0.5 * width * std::cos(facing), 0, 0.5 * width * std::sin(facing)};
      const Vec3 tip{base.x + lean * std::cos(lean_dir), height,
                     base.z + lean * std::sin(lean_dir)};
      Blade b;
      b.v0 = base - half_edge;
      b.e1 = half_edge * 2.0;
      b.e2 = tip - b.v0;
      b.tone = static_cast<float>(rng.uniform());
      b.length = static_cast<float>(length(b.e2));
      b.seed = static_cast<std::uint32_t>(rng.next());
      b.shade = static_cast<float>(
          kAmbient + (1.0 - kAmbient) * std::abs(dot(normalized(cross(b.e1, b.e2)), s.sun)));
      s.blades.push_back(b);
    }
  }
  return s;
}

Camera makeCamera(const Scene& s, const SynthOptions& opt, double x_offset) {
  const double c = std::cos(s.layout.camera_pitch_rad), sn = std::sin(s.layout.camera_pitch_rad);
  Camera cam;
  cam.centre = {x_offset, s.layout.camera_height_m, 0};
  cam.ex = {1, 0, 0};
  cam.ey = {0, -c, -sn};
  cam.ez = {0, -sn, c};
  cam.f = opt.focal_px;
  cam.cx = 0.5 * (opt.width - 1);
  cam.cy = 0.5 * (opt.height - 1);
  return cam;
}

std::vector<Span> bladeSpans(const Scene& s, const Camera& cam, int width, int height) {
  std::vector<Span> spans;
  spans.reserve(s.blades.size());
  for (const Blade& b : s.blades) {
    const cv::Point2d p[3] = {cam.project(b.v0), cam.project(b.v0 + b.e1),
                              cam.project(b.v0 + b.e2)};
    double x0 = p[0].x, x1 = p[0].x, y0 = p[0].y, y1 = p[0].y;
    for (const cv::Point2d& q : p) {
      x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
      y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
    }
    Span sp{std::max(0, static_cast<int>(std::floor(x0)) - 1),
            std::min(width - 1, static_cast<int>(std::ceil(x1)) + 1),
            std::max(0, static_cast<int>(std::floor(y0)) - 1),
            std::min(height - 1, static_cast<int>(std::ceil(y1)) + 1)};
    if (sp.x0 > sp.x1 || sp.y0 > sp.y1) sp = {1, 0, 1, 0};  // off screen: never matches a row
    spans.push_back(sp);
  }
  return spans;
}

// Renders one view into per-pixel radiance (r, g, b, nir), depth and class.
void renderView(const Scene& s, const Camera& cam, int width, int height, cv::Mat& radiance,
                cv::Mat& depth, cv::Mat& cls) {
  radiance.create(height, width, CV_32FC4);
  depth.create(height, width, CV_64FC1);
  cls.create(height, width, CV_8UC1);
  const std::vector<Span> spans = bladeSpans(s, cam, width, height);
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      auto* rad = radiance.ptr<cv::Vec4f>(y);
      auto* dep = depth.ptr<double>(y);
      auto* cl = cls.ptr<std::uint8_t>(y);
      for (int x = 0; x < width; ++x) {
        const Sample smp = castBase(s, cam, cam.ray(x, y));
        rad[x] = {smp.radiance.r, smp.radiance.g, smp.radiance.b, smp.radiance.n};
        dep[x] = smp.depth;
        cl[x] = smp.cls;
      }
      for (size_t i = 0; i < s.blades.size(); ++i) {
        const Span& sp = spans[i];
        if (y < sp.y0 || y > sp.y1) continue;
        const Blade& b = s.blades[i];
        for (int x = sp.x0; x <= sp.x1; ++x) {
          const Vec3 d = cam.ray(x, y);
          double t, along;
          if (!hitBlade(b, cam.centre, d, t, along) || t >= dep[x]) continue;
          const float fp = static_cast<float>(t / cam.f);
          const Spectrum m =
              synth::bladeMaterial(b.tone, static_cast<float>(along), b.length, fp, b.seed) *
              b.shade;
          rad[x] = {m.r, m.g, m.b, m.n};
          dep[x] = t;
          cl[x] = kClassVegetation;
        }
      }
    }
  });
}

}  // namespace

DemoSceneLayout demoSceneLayout() {
  return DemoSceneLayout{};
}

SynthScene renderDemoScene(const SynthOptions& options) {
  if (options.width < 8 || options.height < 8 || options.width > 16384 || options.height > 16384) {
    throw InputError("synthetic scene: image size " + std::to_string(options.width) + "x" +
                     std::to_string(options.height) + " must be between 8 and 16384 per side");
  }
  if (!(options.focal_px > 0) || !std::isfinite(options.focal_px)) {
    throw InputError("synthetic scene: focal_px must be positive and finite");
  }
  if (!(options.baseline_m > 0) || !std::isfinite(options.baseline_m)) {
    throw InputError("synthetic scene: baseline_m must be positive and finite");
  }

  const Scene scene = buildScene(options);
  const Camera left = makeCamera(scene, options, 0.0);
  const Camera right = makeCamera(scene, options, options.baseline_m);

  cv::Mat rad_l, depth_l, cls_l, rad_r, depth_r, cls_r;
  renderView(scene, left, options.width, options.height, rad_l, depth_l, cls_l);
  renderView(scene, right, options.width, options.height, rad_r, depth_r, cls_r);

  SynthScene out;
  out.geometry.focal_px = options.focal_px;
  out.geometry.baseline_m = options.baseline_m;
  out.geometry.cx = left.cx;
  out.geometry.cy = left.cy;
  out.geometry.rgb_is_left = true;

  // Sensor noise comes from OpenCV's RNG, whose sequence is fixed for a given state.
  cv::RNG rng(0x6a09e667f3bcc909ull ^
              (static_cast<std::uint64_t>(options.seed) * 0x9e3779b97f4a7c15ull));
  cv::Mat noise_rgb(options.height, options.width, CV_32FC3);
  cv::Mat noise_nir(options.height, options.width, CV_32FC1);
  rng.fill(noise_rgb, cv::RNG::NORMAL, 0.0, kNoiseRgb);
  rng.fill(noise_nir, cv::RNG::NORMAL, 0.0, kNoiseNir);

  const double f_b = options.focal_px * options.baseline_m;
  out.rgb.create(options.height, options.width, CV_8UC3);
  out.nir.create(options.height, options.width, CV_8UC1);
  out.gt_disparity.create(options.height, options.width, CV_32FC1);
  out.gt_classes = cls_l;
  const float k_rgb = static_cast<float>(kWhiteLevel * kGainRgb);
  const float k_nir = static_cast<float>(kWhiteLevel * kGainNir);
  for (int y = 0; y < options.height; ++y) {
    const auto* rl = rad_l.ptr<cv::Vec4f>(y);
    const auto* rr = rad_r.ptr<cv::Vec4f>(y);
    const auto* nr = noise_rgb.ptr<cv::Vec3f>(y);
    const auto* nn = noise_nir.ptr<float>(y);
    const auto* dl = depth_l.ptr<double>(y);
    auto* bgr = out.rgb.ptr<cv::Vec3b>(y);
    auto* nir = out.nir.ptr<std::uint8_t>(y);
    auto* disp = out.gt_disparity.ptr<float>(y);
    for (int x = 0; x < options.width; ++x) {
      bgr[x] = {cv::saturate_cast<std::uint8_t>(rl[x][2] * k_rgb + nr[x][0]),
                cv::saturate_cast<std::uint8_t>(rl[x][1] * k_rgb + nr[x][1]),
                cv::saturate_cast<std::uint8_t>(rl[x][0] * k_rgb + nr[x][2])};
      nir[x] = cv::saturate_cast<std::uint8_t>(rr[x][3] * k_nir + nn[x]);
      disp[x] = std::isfinite(dl[x]) ? static_cast<float>(f_b / dl[x])
                                     : std::numeric_limits<float>::quiet_NaN();
    }
  }
  return out;
}

}  // namespace msstereo
