// The penalties of one semi-global step, shared by the fast aggregation and its reference so both
// compute P2 the same way.
#pragma once

#include <algorithm>
#include <array>
#include <stdexcept>

#include "msstereo/matching.hpp"

namespace msstereo {

class SemiGlobalPenalties {
 public:
  SemiGlobalPenalties(const SemiGlobalParams& p, const cv::Mat& guide, int width, int height)
      : p1(static_cast<std::uint16_t>(p.p1)),
        guide_(guide),
        border_difference_(p.p2_edge > 0 ? std::min(p.p2_edge, 256) : 256),
        p2_inside_(static_cast<std::uint16_t>(p.p2)) {
    if (p.p1 < 0 || p.p2 < p.p1 || p.p2 > 4096)
      throw std::invalid_argument("aggregateSemiGlobal: need 0 <= P1 <= P2 <= 4096");
    if (p.paths != 4 && p.paths != 8)
      throw std::invalid_argument("aggregateSemiGlobal: paths must be 4 or 8");
    if (p.p2_edge < 0) throw std::invalid_argument("aggregateSemiGlobal: p2_edge must be >= 0");
    if (!guide.empty() && (guide.depth() != CV_8U || guide.cols != width || guide.rows != height ||
                           guide.channels() > 4))
      throw std::invalid_argument(
          "aggregateSemiGlobal: guide must be 8-bit, 1..4 channels, the "
          "size of the cost volume");
    // A step across a guide difference of p2_edge or more is an object border: P2 falls to P1
    // there, so a thin object (a rod 3 px wide) may hold its own depth between its two borders.
    // Any smaller difference is surface texture and keeps the full P2: a P2 that shrinks
    // gradually with the difference (P2 * e / (e + g), measured before) lets texture edges inside
    // a surface step too, and loses the rod at both of its borders by half a P2 each.
    for (int g = 0; g < 256; ++g) {
      const bool border = !guide.empty() && p.p2_edge > 0 && g >= p.p2_edge;
      lut_[g] = static_cast<std::uint16_t>(border ? p.p1 : p.p2);
    }
  }

  /// P2 for the step from pixel (qx, qy) to (x, y): the guide's largest channel difference.
  std::uint16_t p2At(int x, int y, int qx, int qy) const {
    if (guide_.empty()) return lut_[0];
    const int ch = guide_.channels();
    const std::uint8_t* a = guide_.ptr<std::uint8_t>(y) + static_cast<std::size_t>(x) * ch;
    const std::uint8_t* b = guide_.ptr<std::uint8_t>(qy) + static_cast<std::size_t>(qx) * ch;
    int g = 0;
    for (int i = 0; i < ch; ++i) g = std::max(g, std::abs(a[i] - b[i]));
    return lut_[g];
  }

  bool hasGuide() const { return !guide_.empty(); }
  /// With a guide, p2At is p1 for a guide difference of at least borderDifference() (256: never)
  /// and p2Inside() below it, what the table above holds; for code that compares many at once.
  int borderDifference() const { return border_difference_; }
  std::uint16_t p2Inside() const { return p2_inside_; }

  const std::uint16_t p1;

 private:
  cv::Mat guide_;
  int border_difference_;
  std::uint16_t p2_inside_;
  std::array<std::uint16_t, 256> lut_{};
};

}  // namespace msstereo
