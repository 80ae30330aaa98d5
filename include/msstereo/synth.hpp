// A small multispectral scene of known geometry for the demo and for tests: ground plane, grass
// tufts, a post and sky, rendered as a rectified RGB (left) / NIR (right) pair with ground truth.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "msstereo/types.hpp"

namespace msstereo {

struct SynthOptions {
  int width = 640;
  int height = 512;
  double focal_px = 550.0;
  double baseline_m = 0.048;
  std::uint32_t seed = 1;
};

struct SynthScene {
  cv::Mat rgb;           ///< CV_8UC3 BGR, left view (reference)
  cv::Mat nir;           ///< CV_8UC1, right view
  cv::Mat gt_disparity;  ///< CV_32FC1, left-view disparity, NaN where unknown (sky)
  cv::Mat gt_classes;    ///< CV_8UC1 PixelClass per left pixel (vegetation / non-vegetation / sky)
  StereoGeometry geometry;
};

/// Fixed geometry of the demo scene, for tests that compare the ground truth with analytic values.
/// Ground frame: X right (same as camera x), Y up from the ground, Z forward along the ground. The
/// left (RGB) camera is at (0, camera_height_m, 0), the right (NIR) one at (baseline, height, 0);
/// both are pitched down by camera_pitch_rad, so a point's camera depth is
/// z = Z cos(pitch) - (Y - camera_height_m) sin(pitch). Only the grass tufts (positions, sizes)
/// and the textures depend on the seed.
struct DemoSceneLayout {
  double camera_height_m = 0.5;
  double camera_pitch_rad = 0.07;  ///< about 4 degrees: the horizon sits above the image centre
  double post_x_min = -0.62, post_x_max = -0.52;  ///< vertical square post (painted wood)
  double post_z_near = 2.0, post_z_far = 2.1;     ///< its front face is the plane Z = post_z_near
  double post_height_m = 1.1;
  double wall_x_min = 1.6, wall_x_max = 6.0;  ///< low concrete wall in front of the hedge
  double wall_z_near = 6.0, wall_z_far = 6.25;
  double wall_height_m = 1.0;
  double hedge_z_m = 7.5;        ///< hedge face (plane Z = hedge_z_m), across the whole view
  double hedge_height_m = 1.45;  ///< mean height; the top edge is ragged by up to +-0.15 m
  double tuft_z_min = 1.2, tuft_z_max = 5.0;  ///< grass tufts stand between these depths
  double tuft_height_max_m = 0.35;
};

/// The layout renderDemoScene uses.
DemoSceneLayout demoSceneLayout();

/// Renders the demo scene deterministically from the seed. Disparities with the default options
/// span about 3 px (hedge) to 29 px (ground at the bottom edge); they scale with
/// focal_px * baseline_m. Throws InputError for non-positive sizes, focal length or baseline.
SynthScene renderDemoScene(const SynthOptions& options);

}  // namespace msstereo
