// Two binary descriptors of one view in one 64-bit word: the fused pre-match kernel takes one
// second descriptor per view, so two costs that each need only part of the bits share it, and
// the Hamming distance against the other view becomes the sum of the two parts' distances.
#include <opencv2/core/utility.hpp>

#include <stdexcept>

#include "msstereo/matching.hpp"

namespace msstereo {

void mergeDescriptorBits(const DescriptorImage& from_mask, const DescriptorImage& rest,
                         std::uint64_t mask, DescriptorImage& out, const cv::Mat& whole) {
  if (from_mask.width != rest.width || from_mask.height != rest.height ||
      from_mask.bits.size() != rest.bits.size())
    throw std::invalid_argument("mergeDescriptorBits: the two descriptor images differ in size");
  if (!whole.empty() &&
      (whole.type() != CV_8UC1 || whole.cols != rest.width || whole.rows != rest.height))
    throw std::invalid_argument("mergeDescriptorBits: `whole` must be CV_8UC1 of the images' size");
  const std::size_t n = rest.bits.size();
  if (&out != &rest && &out != &from_mask) out.bits.resize(n);
  out.width = rest.width;
  out.height = rest.height;
  const std::uint64_t* a = from_mask.bits.data();
  const std::uint64_t* b = rest.bits.data();
  std::uint64_t* o = out.bits.data();
  const int rows = rest.height;
  const std::size_t w = static_cast<std::size_t>(rest.width);
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * w;
      const std::uint8_t* all = whole.empty() ? nullptr : whole.ptr<std::uint8_t>(y);
      for (std::size_t x = 0; x < w; ++x) {
        const std::uint64_t m = all && all[x] ? ~std::uint64_t{0} : mask;
        o[row + x] = (a[row + x] & m) | (b[row + x] & ~m);
      }
    }
  });
}

}  // namespace msstereo
