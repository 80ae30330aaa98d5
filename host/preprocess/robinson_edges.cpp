// Robinson compass-mask edge image of Algorithm 2: finer-grained edges than Laplace; feeds the
// area descriptor. The eight masks are the Sobel mask rotated in 45 degree steps; opposite masks
// are negatives of each other, so the maximum of the eight is max(|r|) over four masks and is
// never negative. Explicit loop: the kernels' reference, replicated border.
#include "msstereo/preprocess.hpp"

#include <cstdlib>

namespace msstereo {

cv::Mat robinsonEdges(const cv::Mat& gray8) {
  CV_Assert(gray8.type() == CV_8UC1);
  const int w = gray8.cols, h = gray8.rows;
  cv::Mat out(h, w, CV_16UC1);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* r0 = gray8.ptr<std::uint8_t>(std::max(y - 1, 0));
    const std::uint8_t* r1 = gray8.ptr<std::uint8_t>(y);
    const std::uint8_t* r2 = gray8.ptr<std::uint8_t>(std::min(y + 1, h - 1));
    std::uint16_t* o = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < w; ++x) {
      const int xl = std::max(x - 1, 0), xr = std::min(x + 1, w - 1);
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
      o[x] = static_cast<std::uint16_t>(m);
    }
  }
  return out;
}

}  // namespace msstereo
