// Scene files (scene.yaml): reading with strict checks (an unknown or mistyped key is an error that
// names it), writing in the same format with numbers that read back bit for bit, range checks,
// and resizing the rig.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>

#include "io/yaml_file.hpp"
#include "msstereo/scene.hpp"

namespace msstereo {
namespace {

// Shortest decimal that reads back as the same double.
std::string number(double v) {
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

const char* kindName(SceneObject::Kind k) {
  switch (k) {
    case SceneObject::Kind::kBox:
      return "box";
    case SceneObject::Kind::kCylinder:
      return "cylinder";
    case SceneObject::Kind::kHedge:
      return "hedge";
    case SceneObject::Kind::kPanel:
      return "panel";
  }
  return "box";
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c == '\n' ? ' ' : c;
  }
  return q + "\"";
}

// Reading -------------------------------------------------------------------------------------

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError("scene file '" + file_ + "': " + where + ": " + what);
  }

  void checkKeys(const YAML::Node& map, const std::string& where,
                 const std::set<std::string>& allowed) const {
    if (!map.IsMap()) fail(where, "must be a mapping");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) fail(where, "unknown key '" + key + "'");
    }
  }

  template <typename T>
  void get(const YAML::Node& map, const std::string& where, const char* key, T& value) const {
    const YAML::Node n = map[key];
    if (!n) return;
    try {
      value = n.as<T>();
    } catch (const YAML::Exception&) {
      fail(where + "." + key, "wrong type (value '" + (n.IsScalar() ? n.Scalar() : "...") + "')");
    }
    // A NaN position or size would drop the object from the render and make the written
    // scene.yaml unreadable; inf is no place either.
    if constexpr (std::is_floating_point_v<T>)
      if (!std::isfinite(value)) fail(where + "." + key, "must be a finite number");
  }

 private:
  std::string file_;
};

SceneMaterial parseMaterial(const Reader& r, const std::string& where, const std::string& name) {
  for (int i = 0; i < static_cast<int>(SceneMaterial::kCount); ++i) {
    const auto m = static_cast<SceneMaterial>(i);
    if (name == materialName(m)) return m;
  }
  std::string known;
  for (int i = 1; i < static_cast<int>(SceneMaterial::kCount); ++i)
    known += std::string(i > 1 ? ", " : "") + materialName(static_cast<SceneMaterial>(i));
  r.fail(where, "unknown material '" + name + "' (known: " + known + ")");
}

SceneObject parseObject(const Reader& r, const YAML::Node& n, const std::string& where) {
  r.checkKeys(n, where,
              {"type", "name", "material", "x0", "x1", "z0", "z1", "height", "x", "z", "radius",
               "y0", "length", "tilt_deg", "thin"});
  SceneObject o;
  std::string type;
  r.get(n, where, "type", type);
  if (type == "box") {
    o.kind = SceneObject::Kind::kBox;
  } else if (type == "cylinder") {
    o.kind = SceneObject::Kind::kCylinder;
  } else if (type == "hedge") {
    o.kind = SceneObject::Kind::kHedge;
    o.material = SceneMaterial::kHedge;
  } else if (type == "panel") {
    o.kind = SceneObject::Kind::kPanel;
    o.material = SceneMaterial::kSolarGlass;
  } else {
    r.fail(where + ".type", "must be box, cylinder, hedge or panel (got '" + type + "')");
  }
  r.get(n, where, "name", o.name);
  std::string material = materialName(o.material);
  r.get(n, where, "material", material);
  o.material = parseMaterial(r, where + ".material", material);
  r.get(n, where, "x0", o.x0);
  r.get(n, where, "x1", o.x1);
  r.get(n, where, "z0", o.z0);
  r.get(n, where, "z1", o.z1);
  r.get(n, where, "height", o.height);
  r.get(n, where, "x", o.x);
  r.get(n, where, "z", o.z);
  r.get(n, where, "radius", o.radius);
  r.get(n, where, "y0", o.y0);
  r.get(n, where, "length", o.length);
  r.get(n, where, "tilt_deg", o.tilt_deg);
  r.get(n, where, "thin", o.thin);
  return o;
}

GrassPatch parseGrass(const Reader& r, const YAML::Node& n, const std::string& where) {
  r.checkKeys(n, where,
              {"x0", "x1", "z0", "z1", "density", "height_min", "height_max", "dry_fraction",
               "blossoms", "lean"});
  GrassPatch g;
  r.get(n, where, "x0", g.x0);
  r.get(n, where, "x1", g.x1);
  r.get(n, where, "z0", g.z0);
  r.get(n, where, "z1", g.z1);
  r.get(n, where, "density", g.density);
  r.get(n, where, "height_min", g.height_min);
  r.get(n, where, "height_max", g.height_max);
  r.get(n, where, "dry_fraction", g.dry_fraction);
  r.get(n, where, "blossoms", g.blossoms);
  r.get(n, where, "lean", g.lean);
  return g;
}

void range(double v, double lo, double hi, const std::string& where, const char* key) {
  if (!(v >= lo && v <= hi) || !std::isfinite(v)) {
    throw InputError(where + ": " + key + " = " + number(v) + " must be in [" + number(lo) + ", " +
                     number(hi) + "]");
  }
}

}  // namespace

void validateSceneSpec(const SceneSpec& s, const std::string& where) {
  const SceneRig& r = s.rig;
  range(r.width, 16, 8192, where, "rig.width");
  range(r.height, 16, 8192, where, "rig.height");
  range(r.focal_px, 1, 1e5, where, "rig.focal_px");
  range(r.baseline_m, 1e-4, 10, where, "rig.baseline_m");
  range(r.height_m, 0.05, 20, where, "rig.height_m");
  range(r.pitch_deg, -60, 60, where, "rig.pitch_deg");
  range(r.exposure_rgb, 0.01, 100, where, "rig.exposure_rgb");
  range(r.exposure_nir, 0.01, 100, where, "rig.exposure_nir");
  range(r.noise_rgb, 0, 50, where, "rig.noise_rgb");
  range(r.noise_nir, 0, 50, where, "rig.noise_nir");
  range(r.shot_noise, 0, 10, where, "rig.shot_noise");
  range(r.vignetting, 0, 0.9, where, "rig.vignetting");
  range(r.k1, -0.5, 0.5, where, "rig.k1");
  range(r.k2, -0.5, 0.5, where, "rig.k2");
  if (r.nir_bits != 8 && r.nir_bits != 16) {
    throw InputError(where + ": rig.nir_bits must be 8 or 16 (got " + std::to_string(r.nir_bits) +
                     ")");
  }
  range(r.gray_card_rows, 0, r.height / 2, where, "rig.gray_card_rows");
  range(s.ground_slope, -1, 1, where, "ground.slope");
  range(s.ground_cross_slope, -1, 1, where, "ground.cross_slope");
  range(s.lawn_cover, 0, 1, where, "ground.lawn_cover");
  range(s.gravel_cover, 0, 1, where, "ground.gravel_cover");
  range(s.sun_azimuth_deg, -360, 360, where, "sun.azimuth_deg");
  range(s.sun_elevation_deg, 1, 90, where, "sun.elevation_deg");
  range(s.ambient, 0, 1, where, "sun.ambient");
  range(s.clouds, 0, 1, where, "sky.clouds");
  if (s.objects.size() > 60000) throw InputError(where + ": too many objects");
  // object_ids.png is 16 bit: 0 sky, 1 card, 2 ground, then objects and grass patches; more
  // would wrap around and give the last ones the id of the sky.
  if (s.objects.size() + s.grass.size() > 65535 - 3)
    throw InputError(where + ": " + std::to_string(s.objects.size()) + " objects and " +
                     std::to_string(s.grass.size()) +
                     " grass patches are more than the 65532 ids of object_ids.png");
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    const std::string w = where + ": objects[" + std::to_string(i) + "]";
    switch (o.kind) {
      case SceneObject::Kind::kCylinder:
        range(o.radius, 1e-4, 50, w, "radius");
        range(o.height, 1e-3, 100, w, "height");
        break;
      case SceneObject::Kind::kPanel:
        range(o.length, 1e-3, 100, w, "length");
        range(o.tilt_deg, 0, 89, w, "tilt_deg");
        range(o.x1 - o.x0, 1e-3, 1000, w, "x1 - x0");
        break;
      case SceneObject::Kind::kHedge:  // z1 (its back) only matters for shadows
        range(o.x1 - o.x0, 1e-4, 1000, w, "x1 - x0");
        range(o.height, 1e-3, 100, w, "height");
        break;
      default:
        range(o.x1 - o.x0, 1e-4, 1000, w, "x1 - x0");
        range(o.z1 - o.z0, 1e-4, 1000, w, "z1 - z0");
        range(o.height, 1e-3, 100, w, "height");
        break;
    }
  }
  double blades = 0;
  for (size_t i = 0; i < s.grass.size(); ++i) {
    const GrassPatch& g = s.grass[i];
    const std::string w = where + ": grass[" + std::to_string(i) + "]";
    range(g.x1 - g.x0, 0, 1000, w, "x1 - x0");
    range(g.z1 - g.z0, 0, 1000, w, "z1 - z0");
    range(g.density, 0, 20000, w, "density");
    range(g.height_min, 1e-3, 5, w, "height_min");
    range(g.height_max, g.height_min, 5, w, "height_max");
    range(g.dry_fraction, 0, 1, w, "dry_fraction");
    range(g.blossoms, 0, 1, w, "blossoms");
    range(g.lean, 0, 2, w, "lean");
    blades += (g.x1 - g.x0) * (g.z1 - g.z0) * g.density;
  }
  range(blades, 0, 400000, where, "number of grass blades");
}

void resizeSceneRig(SceneSpec& spec, int width, int height) {
  spec.rig.focal_px *= static_cast<double>(width) / spec.rig.width;
  spec.rig.gray_card_rows = static_cast<int>(
      std::lround(static_cast<double>(spec.rig.gray_card_rows) * height / spec.rig.height));
  spec.rig.width = width;
  spec.rig.height = height;
}

SceneSpec loadSceneSpec(const std::string& path) {
  const YAML::Node root = detail::loadYamlFile(path, "scene file");
  const Reader r(path);
  if (!root.IsMap()) r.fail("top level", "must be a mapping");
  r.checkKeys(root, "top level",
              {"name", "description", "seed", "rig", "ground", "sun", "sky", "objects", "grass"});
  SceneSpec s;
  r.get(root, "top level", "name", s.name);
  r.get(root, "top level", "description", s.description);
  r.get(root, "top level", "seed", s.seed);
  if (const YAML::Node n = root["rig"]) {
    r.checkKeys(n, "rig",
                {"width", "height", "focal_px", "baseline_m", "height_m", "pitch_deg",
                 "exposure_rgb", "exposure_nir", "noise_rgb", "noise_nir", "shot_noise",
                 "vignetting", "k1", "k2", "nir_bits", "gray_card_rows"});
    SceneRig& g = s.rig;
    r.get(n, "rig", "width", g.width);
    r.get(n, "rig", "height", g.height);
    r.get(n, "rig", "focal_px", g.focal_px);
    r.get(n, "rig", "baseline_m", g.baseline_m);
    r.get(n, "rig", "height_m", g.height_m);
    r.get(n, "rig", "pitch_deg", g.pitch_deg);
    r.get(n, "rig", "exposure_rgb", g.exposure_rgb);
    r.get(n, "rig", "exposure_nir", g.exposure_nir);
    r.get(n, "rig", "noise_rgb", g.noise_rgb);
    r.get(n, "rig", "noise_nir", g.noise_nir);
    r.get(n, "rig", "shot_noise", g.shot_noise);
    r.get(n, "rig", "vignetting", g.vignetting);
    r.get(n, "rig", "k1", g.k1);
    r.get(n, "rig", "k2", g.k2);
    r.get(n, "rig", "nir_bits", g.nir_bits);
    r.get(n, "rig", "gray_card_rows", g.gray_card_rows);
  }
  if (const YAML::Node n = root["ground"]) {
    r.checkKeys(n, "ground", {"slope", "cross_slope", "lawn_cover", "gravel_cover"});
    r.get(n, "ground", "slope", s.ground_slope);
    r.get(n, "ground", "cross_slope", s.ground_cross_slope);
    r.get(n, "ground", "lawn_cover", s.lawn_cover);
    r.get(n, "ground", "gravel_cover", s.gravel_cover);
  }
  if (const YAML::Node n = root["sun"]) {
    r.checkKeys(n, "sun", {"azimuth_deg", "elevation_deg", "ambient"});
    r.get(n, "sun", "azimuth_deg", s.sun_azimuth_deg);
    r.get(n, "sun", "elevation_deg", s.sun_elevation_deg);
    r.get(n, "sun", "ambient", s.ambient);
  }
  if (const YAML::Node n = root["sky"]) {
    r.checkKeys(n, "sky", {"clouds"});
    r.get(n, "sky", "clouds", s.clouds);
  }
  if (const YAML::Node n = root["objects"]) {
    if (!n.IsSequence()) r.fail("objects", "must be a list");
    for (size_t i = 0; i < n.size(); ++i)
      s.objects.push_back(parseObject(r, n[i], "objects[" + std::to_string(i) + "]"));
  }
  if (const YAML::Node n = root["grass"]) {
    if (!n.IsSequence()) r.fail("grass", "must be a list");
    for (size_t i = 0; i < n.size(); ++i)
      s.grass.push_back(parseGrass(r, n[i], "grass[" + std::to_string(i) + "]"));
  }
  validateSceneSpec(s, "scene file '" + path + "'");
  return s;
}

std::string sceneSpecYaml(const SceneSpec& s) {
  std::ostringstream o;
  const SceneRig& g = s.rig;
  o << "# msstereo scene (msstereo synth --scene FILE); ground frame: X right, Y up, Z forward,\n"
       "# metres; the left (RGB) camera at (0, rig.height_m, 0), the right (NIR) one at\n"
       "# (rig.baseline_m, rig.height_m, 0)\n";
  o << "name: " << quoted(s.name) << "\n";
  o << "description: " << quoted(s.description) << "\n";
  o << "seed: " << s.seed << "\n";
  o << "rig:\n"
    << "  width: " << g.width << "\n  height: " << g.height
    << "\n  focal_px: " << number(g.focal_px) << "\n  baseline_m: " << number(g.baseline_m)
    << "\n  height_m: " << number(g.height_m) << "\n  pitch_deg: " << number(g.pitch_deg)
    << "\n  exposure_rgb: " << number(g.exposure_rgb)
    << "\n  exposure_nir: " << number(g.exposure_nir) << "\n  noise_rgb: " << number(g.noise_rgb)
    << "\n  noise_nir: " << number(g.noise_nir) << "\n  shot_noise: " << number(g.shot_noise)
    << "\n  vignetting: " << number(g.vignetting) << "\n  k1: " << number(g.k1)
    << "\n  k2: " << number(g.k2) << "\n  nir_bits: " << g.nir_bits
    << "\n  gray_card_rows: " << g.gray_card_rows << "\n";
  o << "ground: {slope: " << number(s.ground_slope)
    << ", cross_slope: " << number(s.ground_cross_slope) << ", lawn_cover: " << number(s.lawn_cover)
    << ", gravel_cover: " << number(s.gravel_cover) << "}\n";
  o << "sun: {azimuth_deg: " << number(s.sun_azimuth_deg)
    << ", elevation_deg: " << number(s.sun_elevation_deg) << ", ambient: " << number(s.ambient)
    << "}\n";
  o << "sky: {clouds: " << number(s.clouds) << "}\n";
  o << "objects:" << (s.objects.empty() ? " []" : "") << "\n";
  for (const SceneObject& b : s.objects) {
    o << "  - {type: " << kindName(b.kind) << ", name: " << quoted(b.name)
      << ", material: " << materialName(b.material);
    if (b.kind == SceneObject::Kind::kCylinder) {
      o << ", x: " << number(b.x) << ", z: " << number(b.z) << ", radius: " << number(b.radius)
        << ", height: " << number(b.height);
    } else if (b.kind == SceneObject::Kind::kPanel) {
      o << ", x0: " << number(b.x0) << ", x1: " << number(b.x1) << ", z0: " << number(b.z0)
        << ", y0: " << number(b.y0) << ", length: " << number(b.length)
        << ", tilt_deg: " << number(b.tilt_deg);
    } else {
      o << ", x0: " << number(b.x0) << ", x1: " << number(b.x1) << ", z0: " << number(b.z0)
        << ", z1: " << number(b.z1) << ", height: " << number(b.height);
      if (b.kind == SceneObject::Kind::kBox) o << ", y0: " << number(b.y0);
    }
    o << ", thin: " << (b.thin ? "true" : "false") << "}\n";
  }
  o << "grass:" << (s.grass.empty() ? " []" : "") << "\n";
  for (const GrassPatch& p : s.grass) {
    o << "  - {x0: " << number(p.x0) << ", x1: " << number(p.x1) << ", z0: " << number(p.z0)
      << ", z1: " << number(p.z1) << ", density: " << number(p.density)
      << ", height_min: " << number(p.height_min) << ", height_max: " << number(p.height_max)
      << ", dry_fraction: " << number(p.dry_fraction) << ", blossoms: " << number(p.blossoms)
      << ", lean: " << number(p.lean) << "}\n";
  }
  return o.str();
}

}  // namespace msstereo
