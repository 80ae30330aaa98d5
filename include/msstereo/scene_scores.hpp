// Scores of a pipeline result on a simulated scene: disparity (bad-2, density) over the pixels the
// right camera also sees, the thin-object score, and per-class IoU of the NDVI classification.
#pragma once

#include <opencv2/core.hpp>

#include "msstereo/evaluate.hpp"
#include "msstereo/scene.hpp"
#include "msstereo/traversability_files.hpp"

namespace msstereo {

struct SceneScores {
  DisparityScores disparity;  ///< over known, non-occluded ground truth; missing = bad
  long thin_pixels = 0;       ///< thin-object pixels with known ground truth
  /// Thin-object score: percent of thin pixels whose estimate is within 2 px (missing = miss),
  /// i.e. 100 - bad-2 over the thin mask. 0 when the scene has no thin object.
  double thin_recall = 0;
  /// Intersection over union, in percent, of predicted and true class per class, over the pixels
  /// whose true class is known; a pixel the pipeline left unknown counts against every class.
  double iou_vegetation = 0, iou_non_vegetation = 0, iou_sky = 0;
};

/// `disparity` CV_32FC1 (NaN = none) and `classes` CV_8UC1 PixelClass from the pipeline;
/// `gt_disparity` (NaN = unknown), `gt_classes`, `thin_mask` and `occlusion` (255 = hidden in the
/// right view; may be empty) from the renderer. Throws InputError when the sizes differ.
SceneScores scoreScene(const cv::Mat& disparity, const cv::Mat& classes,
                       const cv::Mat& gt_disparity, const cv::Mat& gt_classes,
                       const cv::Mat& thin_mask, const cv::Mat& occlusion = cv::Mat());

/// Scores against a simulated scene (scene.yaml of `msstereo synth`).
struct SolidObjectScore {
  std::string name;
  double distance = 0;         ///< from the origin to the footprint centre, m
  bool in_view = false;        ///< footprint centre projects into the image and the grid
  bool detected = false;       ///< an obstacle centre within detect_radius of the footprint
  double position_error = -1;  ///< nearest obstacle centre to the footprint centre, m (-1: none)
};
struct TraversabilityScores {
  std::vector<SolidObjectScore> objects;  ///< every solid object of the scene, in scene order
  /// Cells (known class) inside grass patches and > false_radius from every solid object.
  long grass_cells = 0;
  long false_solid_cells = 0;       ///< of those, kSolid
  double false_obstacle_share = 0;  ///< percent
  long false_obstacles = 0;  ///< obstacle entries inside grass patches, > false_radius from solids
  /// Cells of truly free ground or grass (outside every object footprint + false_radius, in front
  /// of hedges, in the view) with a known class, and of those the ones marked free or grass.
  long free_cells = 0, free_correct = 0;
  double free_space_accuracy = 0;  ///< percent
  long free_in_view = 0;  ///< truly free cells in the view, known or not (for the coverage)
};
/// `detect_radius` 0.15 m and `false_radius` 0.20 m are the definitions.
TraversabilityScores scoreTraversability(const SceneSpec& scene, const TraversabilityOutput& out,
                                         double detect_radius = 0.15, double false_radius = 0.20);

}  // namespace msstereo
