// Scene simulator: a description of an outdoor scene in front of the RGB/NIR rig (ground with
// slope, grass, posts, trunks, screw rods, hedges, solar panels, sky, gray card), rendered by ray
// casting into a rectified RGB (left) / NIR (right) pair with exact ground truth.
//
// Ground frame: X right (the camera x axis), Y up from the ground at the rig, Z forward. The left
// (RGB) camera sits at (0, rig.height_m, 0), the right (NIR) one at (rig.baseline_m, height, 0);
// both are pitched down by rig.pitch_deg, so they form a rectified pair and a point's camera depth
// is z = Z cos(pitch) - (Y - height) sin(pitch); disparity = focal_px * baseline_m / z.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "msstereo/calibration.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

/// Surface materials; each has a reflectance in red, green, blue and NIR (materialReflectance).
/// The values are written to materials.png.
enum class SceneMaterial : std::uint8_t {
  kSky = 0,
  kSoil,
  kGravel,
  kLawn,         ///< short green grass on the ground
  kGrass,        ///< green grass blades
  kDryGrass,     ///< straw-coloured blades: little NIR contrast
  kBlossom,      ///< white/yellow flower heads: little NIR contrast
  kHedge,        ///< leafy hedge
  kMossyBark,    ///< tree trunk
  kPaintedWood,  ///< post
  kPaintedMetal,
  kGalvanisedSteel,  ///< screw rods, rails
  kConcrete,
  kSolarGlass,  ///< solar-panel front
  kGrayCard,    ///< the 18 % card at the top of the view
  kWhitePaint,  ///< white-rendered wall, white van body (after kGrayCard: older files keep values)
  kCount
};

/// Mean reflectance of a material (sky: relative radiance of a clear sky), 0..1 per band.
struct BandReflectance {
  float red = 0, green = 0, blue = 0, nir = 0;
  /// (nir - red) / (nir + red) of the reflectance itself.
  float ndvi() const { return (nir - red) / (nir + red); }
};

BandReflectance materialReflectance(SceneMaterial material);
/// Name used in scene files, e.g. "galvanised_steel".
const char* materialName(SceneMaterial material);
/// Ground-truth class of a material: plants (green and dry grass, blossoms, hedge, lawn) are
/// vegetation even where their NDVI is low; a trunk is non-vegetation, moss or not (an obstacle);
/// the sky is sky; the gray card is unknown.
PixelClass materialClass(SceneMaterial material);

/// Camera pair, exposure and sensor model.
struct SceneRig {
  int width = 1280, height = 1024;
  double focal_px = 1100.0;
  double baseline_m = 0.048;
  double height_m = 0.5;      ///< camera height above the ground at the rig
  double pitch_deg = 6.0;     ///< downward tilt of both cameras
  double exposure_rgb = 1.0;  ///< exposure times gain of the RGB camera (1: sun-lit white = 320 DN)
  double exposure_nir = 0.85;  ///< same for the NIR camera (plants are bright in NIR: shorter)
  double noise_rgb = 1.0;      ///< read noise, DN on the 8-bit scale
  double noise_nir = 1.6;
  double shot_noise = 0.03;   ///< photon noise variance per DN
  double vignetting = 0.0;    ///< brightness loss at the image corner, 0..0.9
  double k1 = 0.0, k2 = 0.0;  ///< radial lens distortion (OpenCV model) of both cameras
  int nir_bits = 8;           ///< 8 or 16
  int gray_card_rows = 40;    ///< rows at the top covered by the gray card, 0 = none
};

/// A solid object standing on the ground (its base follows the ground's slope).
struct SceneObject {
  enum class Kind { kBox, kCylinder, kHedge, kPanel };
  Kind kind = Kind::kBox;
  std::string name;
  SceneMaterial material = SceneMaterial::kPaintedWood;
  // box and hedge: X range, Z range (hedge: front face z0 before its relief), height above ground;
  // a box with y0 > 0 is a bar from y0 to y0 + height above the ground.
  double x0 = 0, x1 = 0, z0 = 0, z1 = 0, height = 0;
  // cylinder (vertical): axis at (x, z), radius, height above ground.
  double x = 0, z = 0, radius = 0;
  // panel: a rectangle from x0 to x1 whose lower edge is at depth z0 and height y0 above the
  // ground, rising away from the rig by tilt_deg over `length` metres.
  double y0 = 0, length = 0, tilt_deg = 0;
  bool thin = false;  ///< counts for the thin-object score (thin_mask.png)
};

/// A patch of grass blades (and optional blossoms) on the ground.
struct GrassPatch {
  double x0 = 0, x1 = 0, z0 = 0, z1 = 0;
  double density = 400;  ///< blades per square metre
  double height_min = 0.05, height_max = 0.2;
  double dry_fraction = 0.0;  ///< share of straw-coloured blades
  double blossoms = 0.0;      ///< blossoms per blade
  double lean = 0.3;          ///< largest sideways lean, as a share of the height
};

/// Everything a scene file (scene.yaml) holds.
struct SceneSpec {
  std::string name = "custom";
  std::string description;
  std::uint32_t seed = 1;
  SceneRig rig;
  double ground_slope = 0.0;        ///< dY/dZ of the ground (uphill away from the rig > 0)
  double ground_cross_slope = 0.0;  ///< dY/dX
  double lawn_cover = 0.5;          ///< 0..1 share of the ground covered by short grass
  double gravel_cover = 0.15;       ///< 0..1 share of the bare ground covered by gravel
  double sun_azimuth_deg = 30.0;    ///< from forward (Z) towards right (X)
  double sun_elevation_deg = 40.0;
  double ambient = 0.35;  ///< sky light share of a sun-lit surface's light
  double clouds = 0.5;    ///< 0 (clear) .. 1 (overcast)
  std::vector<SceneObject> objects;
  std::vector<GrassPatch> grass;
};

/// Values of RenderedScene::object_ids besides the objects (kObjectIdFirst + index in
/// SceneSpec::objects) and the grass patches (after the objects, in order).
constexpr std::uint16_t kObjectIdSky = 0, kObjectIdGrayCard = 1, kObjectIdGround = 2,
                        kObjectIdFirst = 3;

/// The rendered pair and its ground truth, all in the left (RGB) view unless said otherwise.
struct RenderedScene {
  cv::Mat rgb;           ///< CV_8UC3 BGR, left view
  cv::Mat nir;           ///< CV_8UC1 or CV_16UC1 (rig.nir_bits), right view
  cv::Mat gt_disparity;  ///< CV_32FC1, NaN where unknown (sky, gray card)
  cv::Mat occlusion;     ///< CV_8UC1, 255 where the left pixel is hidden in (or outside) the right
  cv::Mat classes;       ///< CV_8UC1 PixelClass (gray card: kClassUnknown)
  cv::Mat object_ids;    ///< CV_16UC1: 0 sky, 1 gray card, 2 ground, 3.. objects, then patches
  cv::Mat materials;     ///< CV_8UC1 SceneMaterial
  cv::Mat thin_mask;     ///< CV_8UC1, 255 on objects marked thin
  StereoGeometry geometry;
  StereoCalibration calibration;  ///< M1 D1 M2 D2 R T of the rig (D = distortion, if any)
};

/// Names of the built-in scenes, in the order `msstereo synth --list` prints them.
std::vector<std::string> namedSceneNames();
/// A built-in scene; throws InputError naming `name` (and the known names) when there is none.
SceneSpec namedScene(const std::string& name);

/// Reads a scene file. Throws InputError naming the file and the entry that is missing, unknown,
/// of the wrong type or out of range.
SceneSpec loadSceneSpec(const std::string& path);
/// The scene as YAML text in the format loadSceneSpec reads (numbers round-trip exactly).
std::string sceneSpecYaml(const SceneSpec& spec);
/// Checks ranges (sizes, focal length, baseline, counts); throws InputError naming `where` and the
/// entry.
void validateSceneSpec(const SceneSpec& spec, const std::string& where);
/// Changes the image size, scaling the focal length with the width so the view stays the same.
void resizeSceneRig(SceneSpec& spec, int width, int height);

/// Renders the scene; deterministic for a given spec (same spec, same bytes). Validates first.
RenderedScene renderScene(const SceneSpec& spec);

/// The rig calibration as OpenCV stereo YAML, readable by loadStereoCalibration; with
/// `gray_card_rows` > 0 also the card band (entry gray_card_rows), so process --calib excludes it.
std::string calibrationYaml(const RenderedScene& scene, int gray_card_rows = 0);

/// The files writeSceneFiles writes: rgb.png, nir.png, gt.pfm, nonocc.png (255 = visible in both
/// views), gt_classes.png, object_ids.png, materials.png, thin_mask.png, calib.yaml, scene.yaml.
const std::vector<std::string>& sceneFileNames();

/// Writes sceneFileNames() into `dir` (created if missing), all at once or none (writeFileSet):
/// a failure leaves `dir` as it was, and a success leaves no file of an earlier scene beside them.
void writeSceneFiles(const std::string& dir, const SceneSpec& spec, const RenderedScene& scene);

}  // namespace msstereo
