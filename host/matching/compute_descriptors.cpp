// Binary descriptors of Algorithm 2 (generateLocalDescriptors / generateAreaDescriptors): bit i
// says whether the edge strength at p + a_i exceeds the one at p + b_i. Comparisons of edge
// magnitudes survive the band change far better than comparisons of intensities.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstdlib>

#include "msstereo/matching.hpp"

namespace msstereo {

void computeDescriptors(const cv::Mat& edges16, const SamplingPattern& pattern,
                        DescriptorImage& out) {
  CV_Assert(edges16.type() == CV_16UC1);
  out.width = edges16.cols;
  out.height = edges16.rows;
  out.bits.resize(static_cast<std::size_t>(out.width) * out.height);
  const int w = out.width, h = out.height;
  int r = 0;
  for (const SamplePair& s : pattern)
    r = std::max(
        {r, std::abs(int(s.ax)), std::abs(int(s.ay)), std::abs(int(s.bx)), std::abs(int(s.by))});
  // A replicated border of the pattern's reach turns "nearest border pixel" into plain indexing,
  // and one comparison for a whole row at a time vectorises.
  cv::Mat padded;
  cv::copyMakeBorder(edges16, padded, r, r, r, r, cv::BORDER_REPLICATE);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      std::uint64_t* o = out.bits.data() + static_cast<std::size_t>(y) * w;
      std::fill(o, o + w, std::uint64_t{0});  // the storage is reused from the previous frame
      for (int i = 0; i < 64; ++i) {
        const SamplePair& s = pattern[i];
        const std::uint16_t* pa = padded.ptr<std::uint16_t>(y + r + s.ay) + r + s.ax;
        const std::uint16_t* pb = padded.ptr<std::uint16_t>(y + r + s.by) + r + s.bx;
        for (int x = 0; x < w; ++x) o[x] |= static_cast<std::uint64_t>(pa[x] > pb[x]) << i;
      }
    }
  });
}

}  // namespace msstereo
