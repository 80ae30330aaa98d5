// Internal: text style shared by the pictures' scale bar and legend, so both read alike.
#pragma once

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace msstereo::detail {

constexpr int kAnnotationFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kAnnotationThickness = 1;

/// Font scale that keeps labels legible on small images without dwarfing large ones.
inline double annotationFontScale(int image_width) {
  return std::clamp(image_width / 900.0, 0.35, 0.8);
}

}  // namespace msstereo::detail
