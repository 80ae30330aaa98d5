// NDVI at matched pixels and the vegetation classification.
#pragma once

#include <opencv2/core.hpp>

#include "msstereo/config.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

/// NDVI = (NIR - RED) / (NIR + RED) per reference pixel, with RED from the RGB image and NIR
/// sampled (linear interpolation) at the matched position x -/+ d of the NIR image. Inputs are
/// CV_32FC1 radiometric images scaled to 0..1 (so 8- and 16-bit files give the same NDVI).
/// NaN where the disparity is NaN, the match falls outside the NIR image, or NIR+RED < min_signal.
cv::Mat computeNdvi(const cv::Mat& disparity, const cv::Mat& red01, const cv::Mat& nir01,
                    bool rgb_is_left, double min_signal);

/// computeNdvi straight from the raw images, in one pass without float copies: RED is channel 2
/// of the 8/16-bit BGR image `rgb`, NIR the 8/16-bit one-channel image, each divided by its full
/// value (255 or 65535), which gives the same floats, and so the same NDVI bit for bit, as
/// scaling them to 0..1 first.
cv::Mat computeNdviFromImages(const cv::Mat& disparity, const cv::Mat& rgb, const cv::Mat& nir,
                              bool rgb_is_left, double min_signal);

/// PixelClass per pixel: sky where the sky mask is set, unknown where NDVI is NaN, vegetation
/// where NDVI > threshold, non-vegetation otherwise.
cv::Mat classifyVegetation(const cv::Mat& ndvi, const cv::Mat& sky, double threshold);

}  // namespace msstereo
