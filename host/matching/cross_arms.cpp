// The support arms of aggregateCrossSupport (matching.hpp), from the enhanced reference image.
// Whole rows at a time, one channel plane at a time, so every loop runs on 8-bit vector lanes:
// step k of an arm survives where the pixel k away is similar in every channel and so were all
// steps before it.
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// alive[i] &= |centre[i] - other[i]| < edge, for one channel plane.
inline void keepSimilar(const std::uint8_t* __restrict centre, const std::uint8_t* __restrict other,
                        int n, std::uint8_t edge, std::uint8_t* __restrict alive) {
  for (int i = 0; i < n; ++i) {
    const std::uint8_t a = centre[i], b = other[i];
    const std::uint8_t diff =
        a > b ? static_cast<std::uint8_t>(a - b) : static_cast<std::uint8_t>(b - a);
    alive[i] = static_cast<std::uint8_t>(alive[i] & (diff < edge ? 1 : 0));
  }
}

inline void addAlive(const std::uint8_t* __restrict alive, int n, std::uint8_t* __restrict arm) {
  for (int i = 0; i < n; ++i) arm[i] = static_cast<std::uint8_t>(arm[i] + alive[i]);
}

}  // namespace

CrossArms crossArms(const cv::Mat& guide, int radius, int edge) {
  if (guide.empty() || guide.depth() != CV_8U || guide.channels() > 4)
    throw std::invalid_argument("crossArms: guide must be 8-bit with 1..4 channels");
  if (radius < 0 || radius > 7) throw std::invalid_argument("crossArms: radius must be 0..7");
  if (edge < 1 || edge > 255) throw std::invalid_argument("crossArms: edge must be 1..255");
  CrossArms arms;
  const int w = guide.cols, h = guide.rows;
  arms.width = w;
  arms.height = h;
  arms.radius = radius;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  arms.left.assign(n, 0);
  arms.right.assign(n, 0);
  arms.up.assign(n, 0);
  arms.down.assign(n, 0);
  std::vector<cv::Mat> planes;
  cv::split(guide, planes);
  for (cv::Mat& p : planes)
    if (!p.isContinuous()) p = p.clone();
  const auto e = static_cast<std::uint8_t>(edge);
  // Compared with the centre, not the previous arm pixel: a slow colour ramp ends the arm too.
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    std::vector<std::uint8_t> alive(w);
    for (int y = rows.start; y < rows.end; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * w;
      // Left: centre x, neighbour x - k (none for x < k).
      std::fill(alive.begin(), alive.end(), std::uint8_t{1});
      for (int k = 1; k <= radius && k <= w; ++k) {
        alive[k - 1] = 0;
        for (const cv::Mat& p : planes) {
          const std::uint8_t* c = p.ptr<std::uint8_t>(y);
          keepSimilar(c + k, c, w - k, e, alive.data() + k);
        }
        addAlive(alive.data(), w, arms.left.data() + row);
      }
      // Right: centre x, neighbour x + k (none for x >= w - k).
      std::fill(alive.begin(), alive.end(), std::uint8_t{1});
      for (int k = 1; k <= radius && k <= w; ++k) {
        alive[w - k] = 0;
        for (const cv::Mat& p : planes) {
          const std::uint8_t* c = p.ptr<std::uint8_t>(y);
          keepSimilar(c, c + k, w - k, e, alive.data());
        }
        addAlive(alive.data(), w, arms.right.data() + row);
      }
      // Up and down: the rows y - k and y + k, while they exist.
      for (int dir : {-1, 1}) {
        std::uint8_t* arm = (dir < 0 ? arms.up : arms.down).data() + row;
        std::fill(alive.begin(), alive.end(), std::uint8_t{1});
        for (int k = 1; k <= radius; ++k) {
          const int q = y + dir * k;
          if (q < 0 || q >= h) break;
          for (const cv::Mat& p : planes)
            keepSimilar(p.ptr<std::uint8_t>(y), p.ptr<std::uint8_t>(q), w, e, alive.data());
          addAlive(alive.data(), w, arm);
        }
      }
    }
  });
  return arms;
}

}  // namespace msstereo
