// Spectral materials of the synthetic scene (internal to host/synth). Every texture is a function
// of surface coordinates in metres, so both cameras see the same pattern on the same surface.
#pragma once

#include <cstdint>

#include "msstereo/scene.hpp"
#include "msstereo/types.hpp"

namespace msstereo::synth {

/// Reflectance (or, for the sky, relative radiance) in red, green, blue and near infrared.
struct Spectrum {
  float r = 0, g = 0, b = 0, n = 0;
};

inline Spectrum operator*(const Spectrum& s, float k) {
  return {s.r * k, s.g * k, s.b * k, s.n * k};
}

/// A surface sample: albedo and its class.
struct SurfaceSample {
  Spectrum albedo;
  PixelClass cls = kClassNonVegetation;
  SceneMaterial material = SceneMaterial::kSoil;
};

/// Ground at (x, z) on the ground plane: bare soil, gravel patches and patches of short lawn. The
/// thresholds (on a smooth noise around 0.5) set how much of the ground is lawn, and how much of
/// the rest is gravel: higher thresholds, less cover.
SurfaceSample groundMaterial(float x, float z, float footprint, std::uint32_t seed,
                             float lawn_threshold = 0.56f, float gravel_threshold = 0.57f);

/// Painted wooden post; `u` runs across the face, `y` up, both in metres.
Spectrum postMaterial(float u, float y, float footprint, std::uint32_t seed);

/// Concrete block wall; `u` across, `y` up.
Spectrum wallMaterial(float u, float y, float footprint, std::uint32_t seed);

/// White paint on a rendered wall or a van body; `u` across, `y` up.
Spectrum whitePaintMaterial(float u, float y, float footprint, std::uint32_t seed);

/// Leafy hedge face at (x, y).
Spectrum hedgeMaterial(float x, float y, float footprint, std::uint32_t seed);

/// Height of the ragged hedge top above the ground at x.
float hedgeTop(float x, float mean_height, std::uint32_t seed);

/// A grass blade; `tone` (0..1) is the blade's own shade, `along` runs 0 (base) to 1 (tip),
/// `length_m` is the blade length.
Spectrum bladeMaterial(float tone, float along, float length_m, float footprint,
                       std::uint32_t blade_seed);

/// Sky radiance for a unit viewing direction (y up), relative to the sun-lit white level.
/// Mossy bark of a trunk; `u` runs around the trunk (arc length), `y` up, both in metres.
Spectrum barkMaterial(float u, float y, float footprint, std::uint32_t seed);

/// Galvanised steel of a screw rod or rail: zinc spangle and, along `y`, the M8 thread (1.25 mm
/// pitch), which fades where a pixel covers more than half a turn.
Spectrum galvanisedMaterial(float u, float y, float footprint, std::uint32_t seed);

/// Painted sheet metal with brush marks.
Spectrum paintedMetalMaterial(float u, float y, float footprint, std::uint32_t seed);

/// Front of a solar panel: dark glass over 156 mm cells, light gaps between cells, thin busbars.
Spectrum solarGlassMaterial(float u, float v, float footprint, std::uint32_t seed);

/// A straw-coloured dry blade (same parameters as bladeMaterial).
Spectrum dryBladeMaterial(float tone, float along, float length_m, float footprint,
                          std::uint32_t blade_seed);

/// A blossom; `u`, `v` (0..1) span the flower head.
Spectrum blossomMaterial(float tone, float u, float v, float footprint, std::uint32_t seed);

/// `clouds` 0 (clear) .. 1 (overcast) sets how much of the sky the clouds cover.
Spectrum skyRadiance(float dx, float dy, float dz, std::uint32_t seed, float clouds = 0.5f);

}  // namespace msstereo::synth
