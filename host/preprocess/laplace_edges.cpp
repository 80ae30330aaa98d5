// Laplace edge image of Algorithm 2: strongly enhances gradients; feeds the local descriptor.
// Written as an explicit loop (not cv::Laplacian) because it is the reference the OpenCL and Vulkan
// kernels must match bit for bit, including the replicated border. Rows in parallel, and the
// interior columns without the border clamps so that the compiler vectorises them.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstdlib>

#include "msstereo/preprocess.hpp"

namespace msstereo {

cv::Mat laplaceEdges(const cv::Mat& gray8) {
  CV_Assert(gray8.type() == CV_8UC1);
  const int w = gray8.cols, h = gray8.rows;
  cv::Mat out(h, w, CV_16UC1);
  if (w == 0 || h == 0) return out;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const std::uint8_t* up = gray8.ptr<std::uint8_t>(std::max(y - 1, 0));
      const std::uint8_t* mid = gray8.ptr<std::uint8_t>(y);
      const std::uint8_t* down = gray8.ptr<std::uint8_t>(std::min(y + 1, h - 1));
      std::uint16_t* o = out.ptr<std::uint16_t>(y);
      auto at = [&](int x, int xl, int xr) {
        const int v = up[x] + down[x] + mid[xl] + mid[xr] - 4 * mid[x];
        return static_cast<std::uint16_t>(std::abs(v));
      };
      o[0] = at(0, 0, std::min(1, w - 1));
      for (int x = 1; x < w - 1; ++x) o[x] = at(x, x - 1, x + 1);
      if (w > 1) o[w - 1] = at(w - 1, w - 2, w - 1);
    }
  });
  return out;
}

}  // namespace msstereo
