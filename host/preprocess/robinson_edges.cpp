// Robinson compass-mask edge image of Algorithm 2: finer-grained edges than Laplace; feeds the
// area descriptor. The eight masks are the Sobel mask rotated in 45 degree steps; opposite masks
// are negatives of each other, so the maximum of the eight is max(|r|) over four masks and is
// never negative. Explicit loop: the kernels' reference, replicated border. Rows in parallel, and
// the interior columns without the border clamps so that the compiler vectorises them.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstdlib>

#include "msstereo/preprocess.hpp"

namespace msstereo {

cv::Mat robinsonEdges(const cv::Mat& gray8) {
  CV_Assert(gray8.type() == CV_8UC1);
  const int w = gray8.cols, h = gray8.rows;
  cv::Mat out(h, w, CV_16UC1);
  if (w == 0 || h == 0) return out;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const std::uint8_t* r0 = gray8.ptr<std::uint8_t>(std::max(y - 1, 0));
      const std::uint8_t* r1 = gray8.ptr<std::uint8_t>(y);
      const std::uint8_t* r2 = gray8.ptr<std::uint8_t>(std::min(y + 1, h - 1));
      std::uint16_t* o = out.ptr<std::uint16_t>(y);
      auto at = [&](int x, int xl, int xr) {
        const int a = r0[xl], b = r0[x], c = r0[xr];
        const int d = r1[xl], f = r1[xr];
        const int g = r2[xl], hh = r2[x], i = r2[xr];
        // North, north-west, west, south-west masks (the other four are their negatives).
        const int n = (a + 2 * b + c) - (g + 2 * hh + i);
        const int nw = (2 * a + b + d) - (f + hh + 2 * i);
        const int wv = (a + 2 * d + g) - (c + 2 * f + i);
        const int sw = (d + 2 * g + hh) - (b + 2 * c + f);
        const int m =
            std::max(std::max(std::abs(n), std::abs(nw)), std::max(std::abs(wv), std::abs(sw)));
        return static_cast<std::uint16_t>(m);
      };
      o[0] = at(0, 0, std::min(1, w - 1));
      for (int x = 1; x < w - 1; ++x) o[x] = at(x, x - 1, x + 1);
      if (w > 1) o[w - 1] = at(w - 1, w - 2, w - 1);
    }
  });
  return out;
}

}  // namespace msstereo
