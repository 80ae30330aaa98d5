// Spectral albedos and procedural textures of the demo scene. The reflectances follow typical
// field spectra: chlorophyll absorbs red and reflects strongly in the NIR (NDVI ~0.7-0.8), soil,
// stone, concrete and paint are nearly flat from red to NIR (NDVI ~0).
#include "synth/materials.hpp"

#include <algorithm>
#include <cmath>

#include "synth/value_noise.hpp"

namespace msstereo::synth {
namespace {

// Per-texture salts keep the layers statistically independent for one scene seed.
constexpr std::uint32_t kSaltLawnMask = 0x1b873593u;
constexpr std::uint32_t kSaltGravelMask = 0xcc9e2d51u;
constexpr std::uint32_t kSaltMoisture = 0x85ebca6bu;
constexpr std::uint32_t kSaltSoilGrain = 0xc2b2ae35u;
constexpr std::uint32_t kSaltStones = 0x27d4eb2fu;
constexpr std::uint32_t kSaltLawn = 0x165667b1u;
constexpr std::uint32_t kSaltPost = 0xd3a2646cu;
constexpr std::uint32_t kSaltWall = 0xfd7046c5u;
constexpr std::uint32_t kSaltHedge = 0xb55a4f09u;
constexpr std::uint32_t kSaltSky = 0x2545f491u;
constexpr std::uint32_t kSaltBark = 0x9e3779b1u;
constexpr std::uint32_t kSaltZinc = 0x7a3b9c4du;
constexpr std::uint32_t kSaltMetal = 0x3c6ef35fu;
constexpr std::uint32_t kSaltPanel = 0x4f1bbcdcu;
constexpr std::uint32_t kSaltBlossom = 0x6b43a9b5u;
constexpr std::uint32_t kSaltWhitePaint = 0x8f1bbcd7u;

float clampf(float v, float lo, float hi) {
  return std::min(hi, std::max(lo, v));
}

float smoothstep(float e0, float e1, float v) {
  const float t = clampf((v - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// Fractal noise has a small spread around 0.5; stretch it into a multiplicative shade.
float contrast(float noise, float gain) {
  return std::max(0.2f, 1.0f + gain * (noise - 0.5f));
}

// Fades a detail layer as its cells shrink below two pixels on the surface.
float detailWeight(float cell, float footprint) {
  return clampf(cell / footprint - 1.0f, 0, 1);
}

Spectrum mix(const Spectrum& a, const Spectrum& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t,
          a.n + (b.n - a.n) * t};
}

}  // namespace

SurfaceSample groundMaterial(float x, float z, float footprint, std::uint32_t seed,
                             float lawn_threshold, float gravel_threshold) {
  SurfaceSample s;
  const float lawn = fractalNoise(x, z, 0.55f, 2, footprint, seed ^ kSaltLawnMask);
  if (lawn > lawn_threshold) {
    // Short grass: streaky, with dark gaps between leaves.
    const float leaves = fractalNoise(x, z, 45.0f, 4, footprint, seed ^ kSaltLawn);
    const float hue = valueNoise(x * 1.7f, z * 1.7f, seed ^ kSaltLawn ^ 0x5bd1e995u);
    const Spectrum green{0.065f, 0.12f + 0.025f * hue, 0.045f, 0.46f + 0.06f * hue};
    // Clumps keep some texture in the distance, where the leaf layers fade out.
    const float clumps = fractalNoise(x, z, 9.0f, 2, footprint, seed ^ kSaltLawn ^ 0x2f8d3a1bu);
    s.albedo = green * (contrast(leaves, 2.2f) * contrast(clumps, 1.3f));
    s.cls = kClassVegetation;
    s.material = SceneMaterial::kLawn;
    return s;
  }
  const float moisture = fractalNoise(x, z, 2.5f, 2, footprint, seed ^ kSaltMoisture);
  const float gravel =
      fractalNoise(x + 31.7f, z - 12.1f, 0.8f, 2, footprint, seed ^ kSaltGravelMask);
  if (gravel > gravel_threshold) {
    // Pebbles of about 1.5 cm with their own tint, and dark gaps between them.
    const float cell = 1.0f / 65.0f;
    const float w = detailWeight(cell, footprint);
    const float stones = valueNoise(x * 65.0f, z * 65.0f, seed ^ kSaltStones);
    const float fine = fractalNoise(x, z, 160.0f, 2, footprint, seed ^ kSaltStones ^ 0x68e31da4u);
    const float stone = 0.5f + w * (smoothstep(0.3f, 0.7f, stones) - 0.5f);
    const std::uint32_t id = hashCell(static_cast<std::int32_t>(std::floor(x * 32.0f)),
                                      static_cast<std::int32_t>(std::floor(z * 32.0f)), seed);
    const float tint = unitFromHash(id);
    const Spectrum grey{0.30f + 0.04f * tint, 0.29f + 0.02f * tint, 0.27f, 0.32f + 0.04f * tint};
    s.albedo = grey * ((0.5f + 0.85f * stone) * contrast(fine, 0.9f) * (0.85f + 0.3f * moisture));
    s.material = SceneMaterial::kGravel;
    return s;
  }
  // Bare soil: damp patches, crumbs and clods.
  const float grain = fractalNoise(x, z, 35.0f, 4, footprint, seed ^ kSaltSoilGrain);
  const float crumbs =
      fractalNoise(x, z, 110.0f, 2, footprint, seed ^ kSaltSoilGrain ^ 0x7f4a7c15u);
  const Spectrum soil{0.20f, 0.15f, 0.10f, 0.25f};
  s.albedo = soil * ((0.75f + 0.5f * moisture) * contrast(grain, 2.4f) * contrast(crumbs, 1.2f));
  return s;
}

Spectrum postMaterial(float u, float y, float footprint, std::uint32_t seed) {
  // Vertical wood grain under the paint: cells long in y, narrow across.
  const float grain = fractalNoise(u, y * 0.08f, 70.0f, 3, footprint, seed ^ kSaltPost);
  const float brush = fractalNoise(u, y, 22.0f, 4, footprint, seed ^ kSaltPost ^ 0x3c6ef372u);
  const float flakes =
      fractalNoise(u + 3.3f, y, 14.0f, 3, footprint, seed ^ kSaltPost ^ 0xa54ff53au);
  const Spectrum paint{0.50f, 0.26f, 0.16f, 0.45f};
  const Spectrum wood{0.34f, 0.30f, 0.25f, 0.37f};
  const Spectrum base = mix(paint, wood, smoothstep(0.60f, 0.66f, flakes));
  return base * (contrast(grain, 1.4f) * contrast(brush, 1.6f));
}

Spectrum wallMaterial(float u, float y, float footprint, std::uint32_t seed) {
  constexpr float kCourse = 0.2f, kBlock = 0.4f, kMortar = 0.015f;
  const float course = std::floor(y / kCourse);
  const float shifted = u + (static_cast<int>(course) % 2 != 0 ? 0.5f * kBlock : 0.0f);
  const float block = std::floor(shifted / kBlock);
  const float du = shifted - block * kBlock, dv = y - course * kCourse;
  const float edge = std::min(std::min(du, kBlock - du), std::min(dv, kCourse - dv));
  const float mortar = 1.0f - 0.45f * detailWeight(kMortar, footprint) *
                                  (1.0f - smoothstep(0.5f * kMortar, kMortar, edge));
  const float tone = unitFromHash(hashCell(static_cast<std::int32_t>(block),
                                           static_cast<std::int32_t>(course), seed ^ kSaltWall));
  const float speckle = fractalNoise(u, y, 12.0f, 4, footprint, seed ^ kSaltWall);
  const Spectrum concrete{0.40f, 0.40f, 0.38f, 0.42f};
  return concrete * ((0.8f + 0.4f * tone) * mortar * contrast(speckle, 2.0f));
}

Spectrum whitePaintMaterial(float u, float y, float footprint, std::uint32_t seed) {
  // Render or sheet metal under white paint: a fine grain of a few per cent and faint, broad
  // weathering; no joints or blocks, so the surface is nearly as plain as an overcast sky.
  const float grain = fractalNoise(u, y, 25.0f, 3, footprint, seed ^ kSaltWhitePaint);
  const float weather =
      fractalNoise(u, y, 2.0f, 2, footprint, seed ^ kSaltWhitePaint ^ 0x1c8e5a3bu);
  const Spectrum paint{0.72f, 0.72f, 0.70f, 0.74f};
  return paint * (contrast(grain, 0.8f) * contrast(weather, 0.5f));
}

Spectrum hedgeMaterial(float x, float y, float footprint, std::uint32_t seed) {
  const float w = detailWeight(1.0f / 26.0f, footprint);
  const float leaves = 0.5f + w * (valueNoise(x * 26.0f, y * 26.0f, seed ^ kSaltHedge) - 0.5f);
  const float detail = fractalNoise(x, y, 60.0f, 2, footprint, seed ^ kSaltHedge ^ 0x1f83d9abu);
  const float hue = fractalNoise(x, y, 2.0f, 2, footprint, seed ^ kSaltHedge ^ 0x5be0cd19u);
  const float lit = 0.35f + 0.9f * smoothstep(0.3f, 0.75f, 0.65f * leaves + 0.35f * detail);
  const Spectrum leaf{0.05f, 0.09f + 0.035f * hue, 0.04f, 0.44f + 0.1f * hue};
  return leaf * lit;
}

float hedgeTop(float x, float mean_height, std::uint32_t seed) {
  const float broad = fractalNoise(x, 0.5f, 1.2f, 2, 1e-4f, seed ^ kSaltHedge ^ 0x9b05688cu);
  const float twigs = valueNoise(x * 9.0f, 3.3f, seed ^ kSaltHedge ^ 0x510e527fu);
  return mean_height + 0.2f * (broad - 0.5f) + 0.1f * (twigs - 0.5f);
}

Spectrum bladeMaterial(float tone, float along, float length_m, float footprint,
                       std::uint32_t blade_seed) {
  const float streak = fractalNoise(along * length_m, 0.37f, 40.0f, 2, footprint, blade_seed);
  const Spectrum green{0.055f + 0.02f * tone, 0.11f + 0.035f * tone, 0.04f + 0.01f * tone,
                       0.45f + 0.09f * tone};
  // Blades are darker near the ground, where the rest of the tuft shades them.
  return green * ((0.55f + 0.55f * along) * contrast(streak, 1.0f));
}

Spectrum skyRadiance(float dx, float dy, float dz, std::uint32_t seed, float clouds) {
  const float elevation = std::max(dy, 0.0f);
  const Spectrum horizon{0.52f, 0.54f, 0.57f, 0.36f};
  const Spectrum zenith{0.30f, 0.40f, 0.58f, 0.26f};
  const Spectrum cloud{0.58f, 0.58f, 0.59f, 0.45f};
  const Spectrum clear = mix(horizon, zenith, std::min(1.0f, std::sqrt(elevation) * 1.6f));
  // Clouds on a virtual ceiling: only the direction matters, so both views see the same sky.
  const float k = 1.0f / (elevation + 0.15f);
  const float c = fractalNoise(dx * k, dz * k, 0.8f, 3, 1e-4f, seed ^ kSaltSky);
  return mix(clear, cloud, 0.8f * smoothstep(0.7f - 0.4f * clouds, 0.9f - 0.4f * clouds, c));
}

Spectrum barkMaterial(float u, float y, float footprint, std::uint32_t seed) {
  // Furrows run up the trunk: cells long in y. Moss grows in patches, mostly low on the trunk.
  const float furrows = fractalNoise(u, y * 0.12f, 30.0f, 3, footprint, seed ^ kSaltBark);
  const float ridges = fractalNoise(u, y, 12.0f, 3, footprint, seed ^ kSaltBark ^ 0x1d8e4e27u);
  const float moss_noise = fractalNoise(u, y, 4.0f, 2, footprint, seed ^ kSaltBark ^ 0x2a9c1b7fu);
  const float moss = smoothstep(0.55f, 0.62f, moss_noise + 0.12f * (1.0f - clampf(y, 0, 1)));
  const Spectrum bark{0.16f, 0.12f, 0.09f, 0.22f};
  const Spectrum green_moss{0.08f, 0.12f, 0.05f, 0.34f};
  return mix(bark, green_moss, moss) * (contrast(furrows, 2.6f) * contrast(ridges, 1.2f));
}

Spectrum galvanisedMaterial(float u, float y, float footprint, std::uint32_t seed) {
  constexpr float kPitch = 0.00125f;
  const float w = detailWeight(0.5f * kPitch, footprint);
  const float thread = 0.5f + 0.5f * std::sin(y * (6.2831853f / kPitch));
  const float spangle = fractalNoise(u, y, 180.0f, 2, footprint, seed ^ kSaltZinc);
  const float stains = fractalNoise(u, y, 9.0f, 3, footprint, seed ^ kSaltZinc ^ 0x5851f42du);
  const Spectrum zinc{0.50f, 0.50f, 0.50f, 0.52f};
  return zinc *
         ((1.0f + 0.45f * w * (thread - 0.5f)) * contrast(spangle, 1.2f) * contrast(stains, 1.6f));
}

Spectrum paintedMetalMaterial(float u, float y, float footprint, std::uint32_t seed) {
  const float brush = fractalNoise(u * 0.2f, y, 40.0f, 3, footprint, seed ^ kSaltMetal);
  const float dirt = fractalNoise(u, y, 6.0f, 3, footprint, seed ^ kSaltMetal ^ 0x14057b7eu);
  const Spectrum paint{0.35f, 0.36f, 0.38f, 0.37f};
  return paint * (contrast(brush, 1.4f) * contrast(dirt, 1.8f));
}

Spectrum solarGlassMaterial(float u, float v, float footprint, std::uint32_t seed) {
  constexpr float kCell = 0.156f, kGap = 0.004f, kBusbar = 0.0015f;
  const float cu = u - std::floor(u / kCell) * kCell, cv = v - std::floor(v / kCell) * kCell;
  const float gap = std::min(std::min(cu, kCell - cu), std::min(cv, kCell - cv)) < 0.5f * kGap
                        ? detailWeight(kGap, footprint)
                        : 0.0f;
  const float bus = std::fmod(cu, kCell / 3.0f) < kBusbar ? detailWeight(kBusbar, footprint) : 0.0f;
  const float haze = fractalNoise(u, v, 5.0f, 3, footprint, seed ^ kSaltPanel);
  const Spectrum glass{0.05f, 0.06f, 0.10f, 0.06f};
  const Spectrum backsheet{0.60f, 0.60f, 0.60f, 0.62f};
  const Spectrum busbar{0.45f, 0.45f, 0.46f, 0.47f};
  return mix(mix(glass * contrast(haze, 1.5f), backsheet, gap), busbar, 0.7f * bus);
}

Spectrum dryBladeMaterial(float tone, float along, float length_m, float footprint,
                          std::uint32_t blade_seed) {
  const float streak = fractalNoise(along * length_m, 0.71f, 40.0f, 2, footprint, blade_seed);
  const Spectrum straw{0.33f + 0.06f * tone, 0.29f + 0.04f * tone, 0.16f + 0.02f * tone,
                       0.43f + 0.06f * tone};
  return straw * ((0.6f + 0.5f * along) * contrast(streak, 1.0f));
}

Spectrum blossomMaterial(float tone, float u, float v, float footprint, std::uint32_t seed) {
  // Petals around a darker centre.
  const float du = u - 0.5f, dv = v - 0.5f;
  const float centre = 1.0f - smoothstep(0.05f, 0.12f, du * du + dv * dv);
  const float petals =
      fractalNoise(u * 0.02f, v * 0.02f, 300.0f, 2, footprint, seed ^ kSaltBlossom);
  const Spectrum petal{0.70f + 0.04f * tone, 0.64f + 0.04f * tone, 0.36f + 0.04f * tone,
                       0.76f + 0.04f * tone};
  return petal * ((1.0f - 0.4f * centre) * contrast(petals, 0.8f));
}

}  // namespace msstereo::synth
