// Binary descriptors of Algorithm 2 (generateLocalDescriptors / generateAreaDescriptors): bit i
// says whether the edge strength at p + a_i exceeds the one at p + b_i. Comparisons of edge
// magnitudes survive the band change far better than comparisons of intensities.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <vector>

#include "matching/descriptor_words.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// Bits 16m .. 16m + 15 of a row's descriptors as one 16-bit word per pixel (descriptor_words.hpp):
// bit j says a[j][x] > b[j][x], the edge strengths at the pattern's points of pair 16m + j. One
// pass per word (the stage took 16.7 ms at 1280x1024 with a pass per bit into the 64-bit words,
// 7.0 ms so).
void comparisonWord(const std::array<const std::uint16_t*, 16>& a,
                    const std::array<const std::uint16_t*, 16>& b, int w,
                    std::uint16_t* __restrict word) {
  for (int x = 0; x < w; ++x) {
    std::uint16_t bits = 0;
    for (int j = 0; j < 16; ++j)
      bits |= a[j][x] > b[j][x] ? static_cast<std::uint16_t>(1u << j) : 0;
    word[x] = bits;
  }
}

}  // namespace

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
    std::vector<std::uint16_t> words(static_cast<std::size_t>(4) * w);
    for (int y = rows.start; y < rows.end; ++y) {
      for (int m = 0; m < 4; ++m) {
        std::array<const std::uint16_t*, 16> a, b;
        for (int j = 0; j < 16; ++j) {
          const SamplePair& s = pattern[16 * m + j];
          a[j] = padded.ptr<std::uint16_t>(y + r + s.ay) + r + s.ax;
          b[j] = padded.ptr<std::uint16_t>(y + r + s.by) + r + s.bx;
        }
        comparisonWord(a, b, w, words.data() + static_cast<std::size_t>(m) * w);
      }
      detail::joinDescriptorWords(words.data(), w,
                                  out.bits.data() + static_cast<std::size_t>(y) * w);
    }
  });
}

}  // namespace msstereo
