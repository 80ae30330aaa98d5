// Census transform (Zabih & Woodfill): bit i says whether the neighbour at offset i is darker than
// the centre. Only the order of intensities within the window counts, so any monotone remap of one
// image (a different exposure, gamma or spectral response that keeps the order) leaves it
// unchanged. On a gradient-magnitude image it also survives a contrast inversion between the bands
// (NIR bright where RGB is dark), which the descriptors of the paper only partly do.
#include <opencv2/core/utility.hpp>

#include <stdexcept>
#include <vector>

#include "matching/descriptor_words.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {

int censusBits(int radius_x, int radius_y) {
  return (2 * radius_x + 1) * (2 * radius_y + 1) - 1;
}

namespace {

template <class T>
void censusRows(const cv::Mat& padded, int rx, int ry, int w, const cv::Range& rows,
                DescriptorImage& out) {
  std::vector<std::uint16_t> words(static_cast<std::size_t>(4) * w);
  for (int y = rows.start; y < rows.end; ++y) {
    std::fill(words.begin(), words.end(), std::uint16_t{0});
    const T* __restrict centre = padded.ptr<T>(y + ry) + rx;
    int bit = 0;
    // One neighbour offset for a whole row at a time: the comparison loop vectorises, in the
    // 16-bit lanes of its word (descriptor_words.hpp).
    for (int dy = -ry; dy <= ry; ++dy)
      for (int dx = -rx; dx <= rx; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const T* __restrict n = padded.ptr<T>(y + ry + dy) + rx + dx;
        std::uint16_t* __restrict word = words.data() + static_cast<std::size_t>(bit / 16) * w;
        const std::uint16_t value = static_cast<std::uint16_t>(1u << (bit % 16));
        for (int x = 0; x < w; ++x)
          word[x] = static_cast<std::uint16_t>(word[x] | (n[x] < centre[x] ? value : 0));
        ++bit;
      }
    detail::joinDescriptorWords(words.data(), w, out.bits.data() + static_cast<std::size_t>(y) * w);
  }
}

}  // namespace

void censusTransform(const cv::Mat& image, int radius_x, int radius_y, DescriptorImage& out) {
  if (image.type() != CV_8UC1 && image.type() != CV_16UC1)
    throw std::invalid_argument("censusTransform: image must be CV_8UC1 or CV_16UC1");
  if (radius_x < 0 || radius_y < 0 || censusBits(radius_x, radius_y) > 64 ||
      censusBits(radius_x, radius_y) < 1)
    throw std::invalid_argument("censusTransform: the window must have 1..64 neighbours");
  out.width = image.cols;
  out.height = image.rows;
  out.bits.resize(static_cast<std::size_t>(out.width) * out.height);
  // Replicated border: a neighbour outside the image is the nearest border pixel.
  cv::Mat padded;
  cv::copyMakeBorder(image, padded, radius_y, radius_y, radius_x, radius_x, cv::BORDER_REPLICATE);
  cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
    if (image.depth() == CV_8U)
      censusRows<std::uint8_t>(padded, radius_x, radius_y, image.cols, rows, out);
    else
      censusRows<std::uint16_t>(padded, radius_x, radius_y, image.cols, rows, out);
  });
}

}  // namespace msstereo
