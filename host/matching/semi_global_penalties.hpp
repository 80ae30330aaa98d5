// The penalties of one semi-global step, shared by the fast aggregation and its reference so both
// compute P2 the same way.
#pragma once

#include <algorithm>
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
  }

  /// The largest difference of two pixels' channels (ch of them).
  static int largestDifference(const std::uint8_t* a, const std::uint8_t* b, int ch) {
    int g = 0;
    for (int i = 0; i < ch; ++i) g = std::max(g, a[i] > b[i] ? a[i] - b[i] : b[i] - a[i]);
    return g;
  }

  /// P2 for a step across a guide difference g (0..255). A step across a difference of p2_edge or
  /// more is an object border: P2 falls to P1 there, so a thin object (a rod 3 px wide) may hold
  /// its own depth between its two borders. Any smaller difference is surface texture and keeps
  /// the full P2: a P2 that shrinks gradually with the difference (P2 * e / (e + g), measured
  /// before) lets texture edges inside a surface step too, and loses the rod at both of its
  /// borders by half a P2 each.
  std::uint16_t p2ForDifference(int g) const { return g >= border_difference_ ? p1 : p2_inside_; }

  /// P2 for the step from pixel (qx, qy) to (x, y): the guide's largest channel difference.
  std::uint16_t p2At(int x, int y, int qx, int qy) const {
    if (guide_.empty()) return p2_inside_;
    const int ch = guide_.channels();
    const std::uint8_t* a = guide_.ptr<std::uint8_t>(y) + static_cast<std::size_t>(x) * ch;
    const std::uint8_t* b = guide_.ptr<std::uint8_t>(qy) + static_cast<std::size_t>(qx) * ch;
    return p2ForDifference(largestDifference(a, b, ch));
  }

  bool hasGuide() const { return !guide_.empty(); }

  const std::uint16_t p1;

 private:
  cv::Mat guide_;
  int border_difference_;  // 256 (never) without p2_edge
  std::uint16_t p2_inside_;
};

}  // namespace msstereo
