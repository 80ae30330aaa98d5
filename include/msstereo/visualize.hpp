// Pictures of the pipeline's results, meant for people: colourised disparity with a scale bar,
// class maps, and the paper's overlay (vegetation blue, non-vegetation red over the RGB image).
#pragma once

#include <opencv2/core.hpp>

#include "msstereo/traversability.hpp"

namespace msstereo {

/// Colourises a CV_32FC1 disparity (NaN = invalid, drawn black) with a perceptual colour map over
/// [0, max_disparity] and appends a labelled scale bar below the image. Returns CV_8UC3 (BGR):
/// the top disparity.rows rows are the picture; values outside [0, max] saturate to the ends.
cv::Mat colorizeDisparity(const cv::Mat& disparity, double max_disparity);

/// Renders a CV_8UC1 class map (PixelClass values) as CV_8UC3: vegetation green,
/// non-vegetation red, sky light blue, unknown black; with a small legend. The legend is a strip
/// appended below, so the top classes.rows rows are the class map pixel for pixel. Values that
/// are not a PixelClass throw InputError.
cv::Mat renderClasses(const cv::Mat& classes);

/// The paper's Fig. 5 picture: vegetation blue, non-vegetation red, blended over the RGB image
/// (CV_8UC3 BGR, same size as classes); unknown and sky pixels keep the plain image.
cv::Mat renderOverlay(const cv::Mat& rgb8, const cv::Mat& classes);

/// Bird's-eye picture of the classes (far on top), 1 m distance rings, obstacle boxes, legend.
cv::Mat renderTraversability(const TraversabilityMap& map);

/// The overlay picture with the pixels of solid obstacles marked (yellow, outlined); `overlay`
/// CV_8UC3 and `obstacle_pixels` CV_8UC1 (TraversabilityMap::obstacle_pixels) of one size.
cv::Mat markObstacles(const cv::Mat& overlay, const cv::Mat& obstacle_pixels);

}  // namespace msstereo
