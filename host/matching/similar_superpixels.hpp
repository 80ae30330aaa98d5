// Similarity of two superpixels as the refinements use it: mean colour, mean hue (where both are
// saturated enough for hue to mean anything) and colour variance.
#pragma once

#include <cmath>

#include "msstereo/matching.hpp"

namespace msstereo {

inline bool similarSuperpixels(const SuperpixelStats& s, int a, int b, double color_tolerance,
                               double hue_tolerance, double variance_ratio) {
  if (cv::norm(s.mean_bgr[a] - s.mean_bgr[b]) > color_tolerance) return false;
  if (s.hue_concentration[a] > 0.15f && s.hue_concentration[b] > 0.15f) {
    double dh = std::fabs(s.mean_hue[a] - s.mean_hue[b]);
    dh = std::min(dh, 360.0 - dh);
    if (dh > hue_tolerance) return false;
  }
  const double va = s.color_variance[a] + 4.0, vb = s.color_variance[b] + 4.0;  // +4: noise floor
  return std::max(va, vb) / std::min(va, vb) <= variance_ratio;
}

}  // namespace msstereo
