// Mean reflectances of the scene materials in red, green, blue and NIR (715-780 nm). Typical field
// spectra: chlorophyll absorbs red and reflects strongly in the NIR (NDVI 0.6-0.8); dry grass and
// blossoms are bright in red as well, so their NDVI is low although they are plants; soil, stone,
// paint and metal are nearly flat from red to NIR (NDVI about 0). The procedural textures in
// materials.cpp multiply these spectra (all bands alike), so the NDVI of a surface is its
// material's NDVI wherever it is lit.
#include <iterator>

#include "msstereo/scene.hpp"

namespace msstereo {
namespace {

struct MaterialEntry {
  const char* name;
  BandReflectance reflectance;
  PixelClass cls;
};

constexpr MaterialEntry kMaterials[] = {
    {"sky", {0.40f, 0.46f, 0.58f, 0.31f}, kClassSky},
    {"soil", {0.20f, 0.15f, 0.10f, 0.25f}, kClassNonVegetation},
    {"gravel", {0.32f, 0.30f, 0.27f, 0.34f}, kClassNonVegetation},
    {"lawn", {0.065f, 0.1325f, 0.045f, 0.49f}, kClassVegetation},
    {"grass", {0.065f, 0.1275f, 0.045f, 0.495f}, kClassVegetation},
    {"dry_grass", {0.36f, 0.31f, 0.17f, 0.46f}, kClassVegetation},
    {"blossom", {0.72f, 0.66f, 0.38f, 0.78f}, kClassVegetation},
    {"hedge", {0.05f, 0.1075f, 0.04f, 0.49f}, kClassVegetation},
    // A trunk is an obstacle, moss or not.
    {"mossy_bark", {0.16f, 0.12f, 0.09f, 0.22f}, kClassNonVegetation},
    {"painted_wood", {0.50f, 0.26f, 0.16f, 0.45f}, kClassNonVegetation},
    {"painted_metal", {0.35f, 0.36f, 0.38f, 0.37f}, kClassNonVegetation},
    {"galvanised_steel", {0.50f, 0.50f, 0.50f, 0.52f}, kClassNonVegetation},
    {"concrete", {0.40f, 0.40f, 0.38f, 0.42f}, kClassNonVegetation},
    {"solar_glass", {0.05f, 0.06f, 0.10f, 0.06f}, kClassNonVegetation},
    {"gray_card", {0.18f, 0.18f, 0.18f, 0.18f}, kClassUnknown},
    // White paint: titanium white reflects the NIR as well as the visible.
    {"white_paint", {0.72f, 0.72f, 0.70f, 0.74f}, kClassNonVegetation},
};
static_assert(std::size(kMaterials) == static_cast<size_t>(SceneMaterial::kCount),
              "one entry per SceneMaterial");

const MaterialEntry& entry(SceneMaterial m) {
  const auto i = static_cast<size_t>(m);
  return kMaterials[i < std::size(kMaterials) ? i : 0];
}

}  // namespace

BandReflectance materialReflectance(SceneMaterial material) {
  return entry(material).reflectance;
}

const char* materialName(SceneMaterial material) {
  return entry(material).name;
}

PixelClass materialClass(SceneMaterial material) {
  return entry(material).cls;
}

}  // namespace msstereo
