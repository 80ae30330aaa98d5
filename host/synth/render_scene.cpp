// Ray-cast rendering of a SceneSpec: every pixel of each view casts its own ray against the
// analytic shapes (sloped ground, boxes, vertical cylinders, hedges with a noisy face, panels,
// grass blades), so the two views are exact rectified projections of one scene and the ground truth
// is exact too. Blades are found through per-band lists of their screen bounds (the coarse
// acceleration structure); the few solids are tested directly. Rows run in cv::parallel_for_, and
// every pixel depends only on its own ray, so the result does not depend on the thread count.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "msstereo/scene.hpp"
#include "synth/materials.hpp"
#include "synth/ray_geometry.hpp"
#include "synth/value_noise.hpp"

namespace msstereo {
namespace {

using synth::Box;
using synth::normalized;
using synth::Spectrum;
using synth::Vec3;

constexpr double kDegree = M_PI / 180.0;
constexpr double kWhiteLevel = 320.0;  ///< DN (8-bit scale) of a sun-lit white surface, exposure 1
constexpr float kNirRedLeak = 0.02f;   ///< the 715-780 nm filter passes a little deep red
constexpr double kHedgeRelief = 0.15;  ///< depth of the hedge face's bumps and holes, metres
constexpr int kBandRows = 8;           ///< rows per band of the blade lists
constexpr size_t kMaxBlades = 400000;

struct Camera {
  Vec3 centre, ex, ey, ez;  // camera x (right), y (down), z (forward) in the ground frame
  double f = 1, cx = 0, cy = 0, k1 = 0, k2 = 0;
  bool distorted = false;

  // Rays are scaled so their camera-z component is 1: the ray parameter is the camera depth.
  Vec3 ray(int u, int v) const {
    double xn = (u - cx) / f, yn = (v - cy) / f;
    if (distorted) {
      // Invert the radial model by fixed-point iteration (converges for moderate distortion).
      const double xd = xn, yd = yn;
      for (int i = 0; i < 10; ++i) {
        const double r2 = xn * xn + yn * yn;
        const double k = 1.0 + k1 * r2 + k2 * r2 * r2;
        xn = xd / k;
        yn = yd / k;
      }
    }
    return ex * xn + ey * yn + ez;
  }
  // Pixel of a point in front of the camera; false behind it.
  bool project(Vec3 p, double& u, double& v) const {
    const Vec3 q = p - centre;
    const double z = dot(q, ez);
    if (z <= 1e-6) return false;
    double xn = dot(q, ex) / z, yn = dot(q, ey) / z;
    if (distorted) {
      const double r2 = xn * xn + yn * yn;
      const double k = 1.0 + k1 * r2 + k2 * r2 * r2;
      xn *= k;
      yn *= k;
    }
    u = cx + f * xn;
    v = cy + f * yn;
    return true;
  }
};

struct Solid {
  SceneObject::Kind kind;
  SceneMaterial material;
  std::uint16_t id;
  bool thin;
  Box box;                          // box; hedge and panel: bounds for shadows
  double cx, cz, r, y0, y1;         // cylinder
  Vec3 corner, eu, ev, normal;      // panel: lower-left corner, edge along x, edge up the slope
  double face_z, top_mean, x0, x1;  // hedge
};

struct Blade {
  Vec3 v0, e1, e2;  // base corner, edge to the other base corner, edge to the tip (or 2nd corner)
  float tone, length, shade;
  std::uint32_t seed;
  SceneMaterial material;
  std::uint16_t id;
  bool quad;  // blossoms: parallelogram instead of triangle
};

struct World {
  const SceneSpec* spec;
  std::uint32_t seed;
  Vec3 sun;
  float lawn_threshold, gravel_threshold;
  std::vector<Solid> solids;
  std::vector<Blade> blades;

  double groundY(double x, double z) const {
    return spec->ground_slope * z + spec->ground_cross_slope * x;
  }
};

// One ray's result.
struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Spectrum radiance;
  SceneMaterial material = SceneMaterial::kSky;
  std::uint16_t id = kObjectIdSky;
  bool thin = false;
};

float footprint(double t, double f, double cosine) {
  return static_cast<float>(t / f / std::sqrt(std::max(cosine, 0.05)));
}

double hedgeDepthOffset(double x, double y, std::uint32_t seed) {
  // Bulges towards the rig, holes between the bushes.
  return kHedgeRelief * synth::fractalNoise(static_cast<float>(x), static_cast<float>(y), 2.5f, 3,
                                            1e-4f, seed ^ 0x68bc21ebu);
}

bool hitHedge(const World& w, const Solid& s, Vec3 o, Vec3 d, double& t) {
  if (d.z <= 1e-9) return false;
  double tt = (s.face_z - kHedgeRelief - o.z) / d.z;
  if (tt <= 0) return false;
  for (int i = 0; i < 6; ++i) {
    const Vec3 p = o + d * tt;
    tt = (s.face_z - hedgeDepthOffset(p.x, p.y, w.seed) - o.z) / d.z;
  }
  const Vec3 p = o + d * tt;
  if (p.x < s.x0 || p.x > s.x1) return false;
  const double ground = w.groundY(p.x, p.z);
  const double top =
      ground + synth::hedgeTop(static_cast<float>(p.x), static_cast<float>(s.top_mean), w.seed);
  if (p.y < ground - 0.05 || p.y > top) return false;
  t = tt;
  return true;
}

bool hitPanel(const Solid& s, Vec3 o, Vec3 d, double& t, double& u, double& v) {
  // A parallelogram: two triangles.
  if (synth::hitTriangle(s.corner, s.eu, s.ev, o, d, t, u, v)) return true;
  const Vec3 far = s.corner + s.eu + s.ev;
  if (synth::hitTriangle(far, s.eu * -1.0, s.ev * -1.0, o, d, t, u, v)) {
    u = 1.0 - u;
    v = 1.0 - v;
    return true;
  }
  return false;
}

// Nearest solid along the ray (not blades); `normal` and surface coordinates for shading.
bool castSolids(const World& w, Vec3 o, Vec3 d, double t_max, const Solid*& which, double& t_hit,
                Vec3& normal, float& su, float& sv) {
  which = nullptr;
  t_hit = t_max;
  for (const Solid& s : w.solids) {
    double t = 0;
    switch (s.kind) {
      case SceneObject::Kind::kBox: {
        int axis = 0;
        double sign = 0;
        if (synth::hitBox(s.box, o, d, t, axis, sign) && t < t_hit) {
          which = &s, t_hit = t;
          normal = synth::axisNormal(axis, sign);
          const Vec3 p = o + d * t;
          su = static_cast<float>(axis == 0 ? p.z - s.box.lo.z : p.x - s.box.lo.x);
          sv = static_cast<float>(axis == 1 ? p.z - s.box.lo.z : p.y - s.box.lo.y);
        }
        break;
      }
      case SceneObject::Kind::kCylinder: {
        bool cap = false;
        if (synth::hitVerticalCylinder(s.cx, s.cz, s.r, s.y0, s.y1, o, d, t, cap) && t < t_hit) {
          which = &s, t_hit = t;
          const Vec3 p = o + d * t;
          normal = cap ? Vec3{0, 1, 0} : Vec3{(p.x - s.cx) / s.r, 0, (p.z - s.cz) / s.r};
          su = static_cast<float>(std::atan2(p.x - s.cx, -(p.z - s.cz)) * s.r);
          sv = static_cast<float>(cap ? p.x - s.cx + p.z - s.cz : p.y - s.y0);
        }
        break;
      }
      case SceneObject::Kind::kHedge:
        if (hitHedge(w, s, o, d, t) && t < t_hit) {
          which = &s, t_hit = t;
          normal = {0, 0, -1};
          const Vec3 p = o + d * t;
          su = static_cast<float>(p.x);
          sv = static_cast<float>(p.y);
        }
        break;
      case SceneObject::Kind::kPanel: {
        double u = 0, v = 0;
        if (hitPanel(s, o, d, t, u, v) && t < t_hit) {
          which = &s, t_hit = t;
          normal = s.normal;
          su = static_cast<float>(u * length(s.eu));
          sv = static_cast<float>(v * length(s.ev));
        }
        break;
      }
    }
  }
  return which != nullptr;
}

// Sun light reaching a point: 0 in the shadow of a solid, else 1. Blades cast no shadows (their
// self-shading is in their texture).
double sunVisible(const World& w, Vec3 p, const Solid* self) {
  const Vec3 o = p + w.sun * 1e-3;
  for (const Solid& s : w.solids) {
    if (&s == self && s.kind == SceneObject::Kind::kHedge) continue;  // leaves shade themselves
    double t = 0;
    bool hit = false;
    switch (s.kind) {
      case SceneObject::Kind::kBox:
      case SceneObject::Kind::kHedge: {
        int axis = 0;
        double sign = 0;
        hit = synth::hitBox(s.box, o, w.sun, t, axis, sign);
        break;
      }
      case SceneObject::Kind::kCylinder: {
        bool cap = false;
        hit = synth::hitVerticalCylinder(s.cx, s.cz, s.r, s.y0, s.y1, o, w.sun, t, cap);
        break;
      }
      case SceneObject::Kind::kPanel: {
        double u = 0, v = 0;
        hit = hitPanel(s, o, w.sun, t, u, v);
        break;
      }
    }
    if (hit) return 0.0;
  }
  return 1.0;
}

double irradiance(const World& w, Vec3 normal, double sun_visible) {
  const double a = w.spec->ambient;
  return a + (1.0 - a) * sun_visible * std::max(0.0, dot(normal, w.sun));
}

Spectrum solidTexture(const World& w, const Solid& s, float u, float v, float fp) {
  const std::uint32_t seed = w.seed ^ (0x9e3779b9u * s.id);
  switch (s.material) {
    case SceneMaterial::kMossyBark:
      return synth::barkMaterial(u, v, fp, seed);
    case SceneMaterial::kPaintedWood:
      return synth::postMaterial(u, v, fp, seed);
    case SceneMaterial::kPaintedMetal:
      return synth::paintedMetalMaterial(u, v, fp, seed);
    case SceneMaterial::kGalvanisedSteel:
      return synth::galvanisedMaterial(u, v, fp, seed);
    case SceneMaterial::kConcrete:
      return synth::wallMaterial(u, v, fp, seed);
    case SceneMaterial::kWhitePaint:
      return synth::whitePaintMaterial(u, v, fp, seed);
    case SceneMaterial::kSolarGlass:
      return synth::solarGlassMaterial(u, v, fp, seed);
    case SceneMaterial::kHedge:
      return synth::hedgeMaterial(u, v, fp, seed);
    default: {
      const BandReflectance r = materialReflectance(s.material);
      return {r.red, r.green, r.blue, r.nir};
    }
  }
}

// Ground, solids and sky along one ray.
Hit castBase(const World& w, const Camera& cam, Vec3 d) {
  const Vec3 o = cam.centre;
  Hit h;
  const SceneSpec& sp = *w.spec;
  // Ground plane Y = slope Z + cross X.
  double t_ground = std::numeric_limits<double>::infinity();
  const double denom = d.y - sp.ground_slope * d.z - sp.ground_cross_slope * d.x;
  if (denom < -1e-12) {
    const double t = (sp.ground_slope * o.z + sp.ground_cross_slope * o.x - o.y) / denom;
    if (t > 0) t_ground = t;
  }
  const Solid* solid = nullptr;
  double t_solid = 0;
  Vec3 normal;
  float su = 0, sv = 0;
  const double dl = length(d);
  if (castSolids(w, o, d, t_ground, solid, t_solid, normal, su, sv)) {
    const Vec3 p = o + d * t_solid;
    const float fp = footprint(t_solid, cam.f, std::abs(dot(normal, d)) / dl);
    Spectrum albedo = solidTexture(w, *solid, su, sv, fp);
    double light;
    if (solid->kind == SceneObject::Kind::kHedge) {
      // Leaves face every way: a diffuse hemisphere, darker in the holes of the face.
      const double hole = hedgeDepthOffset(p.x, p.y, w.seed) / kHedgeRelief;
      light = (0.45 + 0.5 * sunVisible(w, p, solid)) * (1.15 - 0.6 * hole);
    } else {
      light = irradiance(w, normal, sunVisible(w, p, solid));
    }
    h.t = t_solid;
    h.radiance = albedo * static_cast<float>(light);
    h.material = solid->material;
    h.id = solid->id;
    h.thin = solid->thin;
    return h;
  }
  if (std::isfinite(t_ground)) {
    const Vec3 p = o + d * t_ground;
    const Vec3 n = normalized({-sp.ground_cross_slope, 1.0, -sp.ground_slope});
    const float fp = footprint(t_ground, cam.f, std::abs(dot(n, d)) / dl);
    const synth::SurfaceSample m =
        synth::groundMaterial(static_cast<float>(p.x), static_cast<float>(p.z), fp, w.seed,
                              w.lawn_threshold, w.gravel_threshold);
    h.t = t_ground;
    h.radiance = m.albedo * static_cast<float>(irradiance(w, n, sunVisible(w, p, nullptr)));
    h.material = m.material;
    h.id = kObjectIdGround;
    return h;
  }
  h.radiance =
      synth::skyRadiance(static_cast<float>(d.x / dl), static_cast<float>(d.y / dl),
                         static_cast<float>(d.z / dl), w.seed, static_cast<float>(sp.clouds));
  return h;
}

bool hitBladeRay(const Blade& b, Vec3 o, Vec3 d, double& t, double& u, double& v) {
  if (synth::hitTriangle(b.v0, b.e1, b.e2, o, d, t, u, v)) return true;
  if (!b.quad) return false;
  const Vec3 far = b.v0 + b.e1 + b.e2;
  if (synth::hitTriangle(far, b.e1 * -1.0, b.e2 * -1.0, o, d, t, u, v)) {
    u = 1.0 - u;
    v = 1.0 - v;
    return true;
  }
  return false;
}

Spectrum bladeTexture(const Blade& b, double u, double v, float fp) {
  switch (b.material) {
    case SceneMaterial::kDryGrass:
      return synth::dryBladeMaterial(b.tone, static_cast<float>(v), b.length, fp, b.seed);
    case SceneMaterial::kBlossom:
      return synth::blossomMaterial(b.tone, static_cast<float>(u), static_cast<float>(v), fp,
                                    b.seed);
    default:
      return synth::bladeMaterial(b.tone, static_cast<float>(v), b.length, fp, b.seed);
  }
}

void addBlades(World& w, const GrassPatch& g, std::uint16_t id, synth::SplitMix& rng) {
  const double area = std::max(0.0, (g.x1 - g.x0) * (g.z1 - g.z0));
  const auto count = static_cast<size_t>(std::llround(area * g.density));
  for (size_t k = 0; k < count && w.blades.size() < kMaxBlades; ++k) {
    const double x = rng.uniform(g.x0, g.x1), z = rng.uniform(g.z0, g.z1);
    const Vec3 base{x, w.groundY(x, z) - 0.01, z};
    const double height = rng.uniform(g.height_min, g.height_max);
    const double lean_dir = rng.uniform(0, 2 * M_PI);
    const double lean = height * rng.uniform(0.0, g.lean);
    // Blades are a few millimetres wide, wider on tall grass.
    const double width = std::max(0.003, height * rng.uniform(0.008, 0.022));
    // Blades roughly face the cameras; edge-on blades would vanish into slivers.
    const double facing = rng.uniform(-1.0, 1.0);
    const Vec3 half_edge{0.5 * width * std::cos(facing), 0, 0.5 * width * std::sin(facing)};
    const Vec3 tip{base.x + lean * std::cos(lean_dir), base.y + height,
                   base.z + lean * std::sin(lean_dir)};
    Blade b;
    b.v0 = base - half_edge;
    b.e1 = half_edge * 2.0;
    b.e2 = tip - b.v0;
    b.tone = static_cast<float>(rng.uniform());
    b.length = static_cast<float>(length(b.e2));
    b.seed = static_cast<std::uint32_t>(rng.next());
    b.material = rng.uniform() < g.dry_fraction ? SceneMaterial::kDryGrass : SceneMaterial::kGrass;
    b.id = id;
    b.quad = false;
    const double a = w.spec->ambient;
    b.shade =
        static_cast<float>(a + (1.0 - a) * std::abs(dot(normalized(cross(b.e1, b.e2)), w.sun)));
    const bool blossom = rng.uniform() < g.blossoms;
    w.blades.push_back(b);
    if (blossom) {
      // A flower head facing the rig, centred on the tip.
      const double size = rng.uniform(0.012, 0.028);
      Blade f = b;
      f.v0 = tip - Vec3{0.5 * size, 0.5 * size, 0};
      f.e1 = {size, 0, 0};
      f.e2 = {0, size, 0};
      f.material = SceneMaterial::kBlossom;
      f.quad = true;
      f.seed = static_cast<std::uint32_t>(rng.next());
      f.shade = static_cast<float>(a + (1.0 - a) * std::max(0.3, w.sun.y));
      w.blades.push_back(f);
    }
  }
}

World buildWorld(const SceneSpec& spec) {
  World w;
  w.spec = &spec;
  w.seed = synth::mixBits(spec.seed ^ 0xa0761d65u);
  const double az = spec.sun_azimuth_deg * kDegree, el = spec.sun_elevation_deg * kDegree;
  w.sun = normalized({std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)});
  // The cover fractions map to thresholds on a smooth noise centred on 0.5 with a spread of about
  // 0.1; 0.5 cover puts the threshold at the noise median.
  w.lawn_threshold = static_cast<float>(0.5 + 0.22 * (0.5 - spec.lawn_cover));
  w.gravel_threshold = static_cast<float>(0.5 + 0.22 * (0.5 - spec.gravel_cover));
  std::uint16_t id = kObjectIdFirst;
  for (const SceneObject& ob : spec.objects) {
    Solid s{};
    s.kind = ob.kind;
    s.material = ob.material;
    s.id = id++;
    s.thin = ob.thin;
    switch (ob.kind) {
      case SceneObject::Kind::kBox: {
        const double g = w.groundY(0.5 * (ob.x0 + ob.x1), 0.5 * (ob.z0 + ob.z1));
        const double base = ob.y0 > 0 ? g + ob.y0 : g - 0.1;  // y0 > 0: a raised bar
        s.box = {{ob.x0, base, ob.z0}, {ob.x1, (ob.y0 > 0 ? base : g) + ob.height, ob.z1}};
        break;
      }
      case SceneObject::Kind::kCylinder: {
        const double g = w.groundY(ob.x, ob.z);
        s.cx = ob.x, s.cz = ob.z, s.r = ob.radius, s.y0 = g - 0.1, s.y1 = g + ob.height;
        s.box = {{ob.x - ob.radius, s.y0, ob.z - ob.radius},
                 {ob.x + ob.radius, s.y1, ob.z + ob.radius}};
        break;
      }
      case SceneObject::Kind::kHedge: {
        const double g = w.groundY(0.5 * (ob.x0 + ob.x1), ob.z0);
        s.face_z = ob.z0, s.top_mean = ob.height, s.x0 = ob.x0, s.x1 = ob.x1;
        s.box = {{ob.x0, g - 0.1, ob.z0}, {ob.x1, g + ob.height, std::max(ob.z1, ob.z0 + 0.1)}};
        break;
      }
      case SceneObject::Kind::kPanel: {
        const double tilt = ob.tilt_deg * kDegree;
        const double g = w.groundY(0.5 * (ob.x0 + ob.x1), ob.z0);
        s.corner = {ob.x0, g + ob.y0, ob.z0};
        s.eu = {ob.x1 - ob.x0, 0, 0};
        s.ev = {0, ob.length * std::sin(tilt), ob.length * std::cos(tilt)};
        s.normal = normalized(cross(s.ev, s.eu));  // faces the rig and the sky
        const Vec3 far = s.corner + s.eu + s.ev;
        s.box = {{ob.x0, s.corner.y, ob.z0}, {ob.x1, far.y, far.z}};
        break;
      }
    }
    w.solids.push_back(s);
  }
  synth::SplitMix rng(0x51ed270b27a3ddafull ^ (static_cast<std::uint64_t>(spec.seed) << 17));
  for (const GrassPatch& g : spec.grass) addBlades(w, g, id++, rng);
  return w;
}

Camera makeCamera(const SceneSpec& spec, double x_offset, bool distorted) {
  const double p = spec.rig.pitch_deg * kDegree;
  const double c = std::cos(p), sn = std::sin(p);
  Camera cam;
  cam.centre = {x_offset, spec.rig.height_m, 0};
  cam.ex = {1, 0, 0};
  cam.ey = {0, -c, -sn};
  cam.ez = {0, -sn, c};
  cam.f = spec.rig.focal_px;
  cam.cx = 0.5 * (spec.rig.width - 1);
  cam.cy = 0.5 * (spec.rig.height - 1);
  cam.k1 = spec.rig.k1;
  cam.k2 = spec.rig.k2;
  cam.distorted = distorted && (spec.rig.k1 != 0 || spec.rig.k2 != 0);
  return cam;
}

// Per band of kBandRows rows: the blades whose screen bounds reach into it.
struct BladeBounds {
  std::vector<cv::Rect> rects;
  std::vector<std::vector<std::uint32_t>> bands;
};

BladeBounds bladeBounds(const World& w, const Camera& cam, int width, int height) {
  BladeBounds bb;
  bb.rects.resize(w.blades.size());
  bb.bands.resize((height + kBandRows - 1) / kBandRows);
  for (size_t i = 0; i < w.blades.size(); ++i) {
    const Blade& b = w.blades[i];
    const Vec3 corners[4] = {b.v0, b.v0 + b.e1, b.v0 + b.e2, b.v0 + b.e1 + b.e2};
    double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
    bool visible = true;
    for (int k = 0; k < 4; ++k) {
      double u, v;
      if (!cam.project(corners[k], u, v)) {
        visible = false;
        break;
      }
      x0 = std::min(x0, u), x1 = std::max(x1, u), y0 = std::min(y0, v), y1 = std::max(y1, v);
    }
    // Corners just in front of the camera project far outside: clamp before converting to int.
    x0 = std::clamp(x0, -1e6, 1e6), x1 = std::clamp(x1, -1e6, 1e6);
    y0 = std::clamp(y0, -1e6, 1e6), y1 = std::clamp(y1, -1e6, 1e6);
    // Lens distortion bends the edges a little: pad the bounds.
    const double pad = 2.0 + (cam.distorted ? 0.02 * std::max(x1 - x0, y1 - y0) : 0.0);
    const int ix0 = std::max(0, static_cast<int>(std::floor(x0 - pad)));
    const int ix1 = std::min(width - 1, static_cast<int>(std::ceil(x1 + pad)));
    const int iy0 = std::max(0, static_cast<int>(std::floor(y0 - pad)));
    const int iy1 = std::min(height - 1, static_cast<int>(std::ceil(y1 + pad)));
    if (!visible || ix0 > ix1 || iy0 > iy1) continue;
    bb.rects[i] = cv::Rect(ix0, iy0, ix1 - ix0 + 1, iy1 - iy0 + 1);
    for (int band = iy0 / kBandRows; band <= iy1 / kBandRows; ++band)
      bb.bands[band].push_back(static_cast<std::uint32_t>(i));
  }
  return bb;
}

// One rendered view: radiance (r, g, b, nir), depth, material, object id, thin flag.
struct View {
  cv::Mat radiance, depth, material, id, thin;
};

View renderView(const World& w, const Camera& cam) {
  const SceneRig& rig = w.spec->rig;
  const int width = rig.width, height = rig.height;
  View out;
  out.radiance.create(height, width, CV_32FC4);
  out.depth.create(height, width, CV_64FC1);
  out.material.create(height, width, CV_8UC1);
  out.id.create(height, width, CV_16UC1);
  out.thin.create(height, width, CV_8UC1);
  const BladeBounds bb = bladeBounds(w, cam, width, height);
  const BandReflectance card = materialReflectance(SceneMaterial::kGrayCard);
  const float card_light = static_cast<float>(0.5 + 0.5 * w.spec->ambient);
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      auto* rad = out.radiance.ptr<cv::Vec4f>(y);
      auto* dep = out.depth.ptr<double>(y);
      auto* mat = out.material.ptr<std::uint8_t>(y);
      auto* ids = out.id.ptr<std::uint16_t>(y);
      auto* thin = out.thin.ptr<std::uint8_t>(y);
      if (y < rig.gray_card_rows) {
        // The card is mounted just in front of the lenses: flat, evenly lit, no depth.
        for (int x = 0; x < width; ++x) {
          rad[x] = cv::Vec4f(card.red, card.green, card.blue, card.nir) * card_light;
          dep[x] = std::numeric_limits<double>::infinity();
          mat[x] = static_cast<std::uint8_t>(SceneMaterial::kGrayCard);
          ids[x] = kObjectIdGrayCard;
          thin[x] = 0;
        }
        continue;
      }
      for (int x = 0; x < width; ++x) {
        const Hit h = castBase(w, cam, cam.ray(x, y));
        rad[x] = {h.radiance.r, h.radiance.g, h.radiance.b, h.radiance.n};
        dep[x] = h.t;
        mat[x] = static_cast<std::uint8_t>(h.material);
        ids[x] = h.id;
        thin[x] = h.thin ? 255 : 0;
      }
      for (const std::uint32_t i : bb.bands[y / kBandRows]) {
        const cv::Rect& r = bb.rects[i];
        if (y < r.y || y >= r.y + r.height) continue;
        const Blade& b = w.blades[i];
        for (int x = r.x; x < r.x + r.width; ++x) {
          const Vec3 d = cam.ray(x, y);
          double t, u, v;
          if (!hitBladeRay(b, cam.centre, d, t, u, v) || t >= dep[x]) continue;
          const float fp = static_cast<float>(t / cam.f);
          const Vec3 p = cam.centre + d * t;
          const float lit = static_cast<float>(0.35 + 0.65 * sunVisible(w, p, nullptr));
          const Spectrum m = bladeTexture(b, u, v, fp) * (b.shade * lit);
          rad[x] = {m.r, m.g, m.b, m.n};
          dep[x] = t;
          mat[x] = static_cast<std::uint8_t>(b.material);
          ids[x] = b.id;
          thin[x] = 0;
        }
      }
    }
  });
  return out;
}

// Sensor: exposure and gain, vignetting, photon and read noise, quantisation.
void exposeViews(const SceneRig& rig, std::uint32_t seed, const cv::Mat& left_radiance,
                 const cv::Mat& right_radiance, cv::Mat& rgb, cv::Mat& nir) {
  const int width = rig.width, height = rig.height;
  // OpenCV's RNG gives the same sequence for the same state on every platform.
  cv::RNG rng(0x6a09e667f3bcc909ull ^ (static_cast<std::uint64_t>(seed) * 0x9e3779b97f4a7c15ull));
  cv::Mat noise_rgb(height, width, CV_32FC3), noise_nir(height, width, CV_32FC1);
  rng.fill(noise_rgb, cv::RNG::NORMAL, 0.0, 1.0);
  rng.fill(noise_nir, cv::RNG::NORMAL, 0.0, 1.0);
  rgb.create(height, width, CV_8UC3);
  nir.create(height, width, rig.nir_bits == 16 ? CV_16UC1 : CV_8UC1);
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  const double r2_corner = cx * cx + cy * cy;
  const float k_rgb = static_cast<float>(kWhiteLevel * rig.exposure_rgb);
  const float k_nir = static_cast<float>(kWhiteLevel * rig.exposure_nir);
  auto noisy = [&](float dn, float read, float unit) {
    const float sigma =
        std::sqrt(read * read + static_cast<float>(rig.shot_noise) * std::max(dn, 0.0f));
    return dn + sigma * unit;
  };
  for (int y = 0; y < height; ++y) {
    const auto* rl = left_radiance.ptr<cv::Vec4f>(y);
    const auto* rr = right_radiance.ptr<cv::Vec4f>(y);
    const auto* nr = noise_rgb.ptr<cv::Vec3f>(y);
    const auto* nn = noise_nir.ptr<float>(y);
    auto* bgr = rgb.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / r2_corner;
      const float vig = static_cast<float>(1.0 - rig.vignetting * r2);
      const float read_rgb = static_cast<float>(rig.noise_rgb);
      bgr[x] = {cv::saturate_cast<std::uint8_t>(noisy(rl[x][2] * k_rgb * vig, read_rgb, nr[x][0])),
                cv::saturate_cast<std::uint8_t>(noisy(rl[x][1] * k_rgb * vig, read_rgb, nr[x][1])),
                cv::saturate_cast<std::uint8_t>(noisy(rl[x][0] * k_rgb * vig, read_rgb, nr[x][2]))};
      const float n_dn = noisy((rr[x][3] + kNirRedLeak * rr[x][0]) * k_nir * vig,
                               static_cast<float>(rig.noise_nir), nn[x]);
      if (rig.nir_bits == 16) {
        nir.ptr<std::uint16_t>(y)[x] = cv::saturate_cast<std::uint16_t>(n_dn * 257.0f);
      } else {
        nir.ptr<std::uint8_t>(y)[x] = cv::saturate_cast<std::uint8_t>(n_dn);
      }
    }
  }
}

}  // namespace

RenderedScene renderScene(const SceneSpec& spec) {
  validateSceneSpec(spec, "scene '" + spec.name + "'");
  const SceneRig& rig = spec.rig;
  const World world = buildWorld(spec);
  const bool distorted = rig.k1 != 0 || rig.k2 != 0;
  // Ground truth lives in the ideal pinhole views; with distortion the images are rendered again
  // through the lens model.
  const View left = renderView(world, makeCamera(spec, 0.0, false));
  const View right = renderView(world, makeCamera(spec, rig.baseline_m, false));

  RenderedScene out;
  if (distorted) {
    const View left_d = renderView(world, makeCamera(spec, 0.0, true));
    const View right_d = renderView(world, makeCamera(spec, rig.baseline_m, true));
    exposeViews(rig, spec.seed, left_d.radiance, right_d.radiance, out.rgb, out.nir);
  } else {
    exposeViews(rig, spec.seed, left.radiance, right.radiance, out.rgb, out.nir);
  }

  const int width = rig.width, height = rig.height;
  const double fb = rig.focal_px * rig.baseline_m;
  out.gt_disparity.create(height, width, CV_32FC1);
  out.occlusion.create(height, width, CV_8UC1);
  out.classes.create(height, width, CV_8UC1);
  out.materials = left.material;
  out.object_ids = left.id;
  out.thin_mask = left.thin;
  for (int y = 0; y < height; ++y) {
    const auto* dl = left.depth.ptr<double>(y);
    const auto* dr = right.depth.ptr<double>(y);
    const auto* mat = left.material.ptr<std::uint8_t>(y);
    auto* disp = out.gt_disparity.ptr<float>(y);
    auto* occ = out.occlusion.ptr<std::uint8_t>(y);
    auto* cls = out.classes.ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      cls[x] = materialClass(static_cast<SceneMaterial>(mat[x]));
      if (!std::isfinite(dl[x])) {
        disp[x] = std::numeric_limits<float>::quiet_NaN();
        occ[x] = 0;
        continue;
      }
      const double d = fb / dl[x];
      disp[x] = static_cast<float>(d);
      // Visible in the right view when a neighbouring right pixel sees the same depth.
      const double xr = x - d;
      bool visible = false;
      for (const int xi : {static_cast<int>(std::floor(xr)), static_cast<int>(std::ceil(xr))}) {
        if (xi < 0 || xi >= width) continue;
        visible |= std::abs(dr[xi] - dl[x]) <= 0.01 * dl[x] + 0.005;
      }
      occ[x] = visible ? 0 : 255;
    }
  }

  out.geometry.focal_px = rig.focal_px;
  out.geometry.baseline_m = rig.baseline_m;
  out.geometry.cx = 0.5 * (width - 1);
  out.geometry.cy = 0.5 * (height - 1);
  out.geometry.rgb_is_left = true;
  StereoCalibration& c = out.calibration;
  c.M1 = (cv::Mat_<double>(3, 3) << rig.focal_px, 0, out.geometry.cx, 0, rig.focal_px,
          out.geometry.cy, 0, 0, 1);
  c.M2 = c.M1.clone();
  c.D1 = (cv::Mat_<double>(1, 5) << rig.k1, rig.k2, 0, 0, 0);
  c.D2 = c.D1.clone();
  c.R = cv::Mat::eye(3, 3, CV_64F);
  // OpenCV convention: X2 = R X1 + T; the right camera is baseline_m to the right.
  c.T = (cv::Mat_<double>(3, 1) << -rig.baseline_m, 0, 0);
  c.image_size = cv::Size(width, height);
  return out;
}

}  // namespace msstereo
