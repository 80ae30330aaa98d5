// Pre-processing stages: sky mask, enhanceImage, Laplace and Robinson edge images.
// Images are cv::Mat; 8-bit unless stated. Borders are handled by replicating the edge pixel,
// the same rule the compute kernels follow.
#pragma once

#include <opencv2/core.hpp>

#include "msstereo/config.hpp"

namespace msstereo {

/// Sky mask of a BGR image (8-bit): CV_8UC1, 255 = sky, same size as the input. `first_row`: the
/// first image row that can see the scene (below a gray card across the top, as the paper mounts
/// it); with connected_to_top the sky is flooded from that row, and rows above it are never sky.
/// Without the NIR view: the texture and NIR tests use the RGB image only.
cv::Mat computeSkyMask(const cv::Mat& rgb8, const SkyConfig& config, int first_row = 0);

/// With the (rectified) NIR view `nir8` (CV_8UC1, the RGB image's size, or empty): a bluish sky
/// pixel is dark in the NIR (config.blue_nir_ratio_max); the sky is at infinity, so the NIR pixel
/// at the same coordinates sees the same sky. `nir_textured` (optional) receives CV_8UC1, 255
/// where the NIR view has texture above config.texture_max, for removeMatchedSky's per-superpixel
/// test. With config.find_gray_card a uniform dark band across the top (the rig's gray card) is
/// found in the image and treated like first_row.
cv::Mat computeSkyMask(const cv::Mat& rgb8, const cv::Mat& nir8, const SkyConfig& config,
                       int first_row = 0, cv::Mat* nir_textured = nullptr);

/// Contrast enhancement (CLAHE; on the L channel for colour) followed by a median filter.
/// Input 8-bit, 1 or 3 channels; output the same type. = medianFilter(enhanceContrast(...)).
cv::Mat enhanceImage(const cv::Mat& image8, const EnhanceConfig& config);

/// The contrast half of enhanceImage (CLAHE only).
cv::Mat enhanceContrast(const cv::Mat& image8, const EnhanceConfig& config);

/// The filter half: the median of each channel over a ksize x ksize window (ksize odd, 3..7;
/// border pixels replicated), what cv::medianBlur computes; ksize 0 or 1 returns the input. The
/// compute backends run it too.
cv::Mat medianFilter(const cv::Mat& image8, int ksize);

/// |Laplacian| with the 4-neighbour kernel [0 1 0; 1 -4 1; 0 1 0] of an 8-bit gray image:
/// CV_16UC1, values 0..1020.
cv::Mat laplaceEdges(const cv::Mat& gray8);

/// Robinson compass edge image: the maximum response of the eight compass masks (the Sobel-like
/// 3x3 mask rotated in 45 degree steps) of an 8-bit gray image: CV_16UC1, values 0..1020.
cv::Mat robinsonEdges(const cv::Mat& gray8);

/// Converts any 8/16-bit, 1/3/4-channel image to 8-bit (16-bit scaled by its own maximum
/// bit depth, 65535 -> 255).
cv::Mat to8Bit(const cv::Mat& image);

/// Gray version of an 8-bit image (BGR -> luminance; gray passes through).
cv::Mat toGray(const cv::Mat& image8);

}  // namespace msstereo
