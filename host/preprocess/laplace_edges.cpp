// Laplace edge image of Algorithm 2: strongly enhances gradients; feeds the local descriptor.
// Written as an explicit loop (not cv::Laplacian) because it is the reference the OpenCL and Vulkan
// kernels must match bit for bit, including the replicated border.
#include "msstereo/preprocess.hpp"

#include <cstdlib>

namespace msstereo {

cv::Mat laplaceEdges(const cv::Mat& gray8) {
  CV_Assert(gray8.type() == CV_8UC1);
  const int w = gray8.cols, h = gray8.rows;
  cv::Mat out(h, w, CV_16UC1);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* up = gray8.ptr<std::uint8_t>(std::max(y - 1, 0));
    const std::uint8_t* mid = gray8.ptr<std::uint8_t>(y);
    const std::uint8_t* down = gray8.ptr<std::uint8_t>(std::min(y + 1, h - 1));
    std::uint16_t* o = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < w; ++x) {
      const int xl = std::max(x - 1, 0), xr = std::min(x + 1, w - 1);
      const int v = up[x] + down[x] + mid[xl] + mid[xr] - 4 * mid[x];
      o[x] = static_cast<std::uint16_t>(std::abs(v));
    }
  }
  return out;
}

}  // namespace msstereo
