// Dense self-similarity descriptor (in the spirit of DASC, Kim et al. CVPR 2015): how similar the
// patch around a pixel is to the patches at 16 offsets around it, within one image, and then only
// the ORDER of those similarities, as 64 bits. Two bands that map the same scene regions to
// different (even inverted, or many-to-one) intensities still agree on which neighbours belong to
// the same surface as the pixel, so the pattern survives the band change where intensities and
// edge signs do not. |a - b| is the same for an image and its inverse.
//
// S_k(p) = sum over the (2b+1)^2 box around p of |I(q) - I(q + o_k)|; bit 4k+j (j = 0..3) says
// S_k < S_((k + j + 1) mod 16): each offset against its next four on the two rings of offsets.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
constexpr int kOffsets = 16;

// Alternating radii, so that the cyclic neighbours compared by the bits mix near and far.
std::array<cv::Point, kOffsets> selfSimilarityOffsets(int radius) {
  std::array<cv::Point, kOffsets> o;
  for (int k = 0; k < kOffsets; ++k) {
    const double a = (k / 2) * CV_PI / 4.0 + (k % 2) * CV_PI / 8.0;
    const int r = (k % 2) ? 2 * radius : radius;
    o[k] = cv::Point(static_cast<int>(std::lround(r * std::cos(a))),
                     static_cast<int>(std::lround(r * std::sin(a))));
  }
  return o;
}

void selfSimilarityDescriptors(const cv::Mat& gray8, int radius, int box_radius,
                               DescriptorImage& out) {
  if (gray8.type() != CV_8UC1)
    throw std::invalid_argument("selfSimilarityDescriptors: image must be CV_8UC1");
  if (radius < 1 || radius > 16 || box_radius < 0 || box_radius > 3)
    throw std::invalid_argument("selfSimilarityDescriptors: radius 1..16, box_radius 0..3");
  const int w = gray8.cols, h = gray8.rows, bx = box_radius, pad = 2 * radius + bx;
  const int span = 2 * bx + 1;
  out.width = w;
  out.height = h;
  out.bits.resize(static_cast<std::size_t>(w) * h);
  // One replicated border for both the offsets and the box: every pixel outside the image is
  // the nearest border pixel.
  cv::Mat padded;
  cv::copyMakeBorder(gray8, padded, pad, pad, pad, pad, cv::BORDER_REPLICATE);
  const std::array<cv::Point, kOffsets> off = selfSimilarityOffsets(radius);
  // S_k for every offset: (2b+1)^2 * 255 <= 12495 fits 16 bits. The box is summed as plain
  // column then row sums of span terms (vectorised adds); cv::boxFilter into 16 bits measured
  // 15x slower here.
  std::array<cv::Mat, kOffsets> sums;
  cv::parallel_for_(cv::Range(0, kOffsets), [&](const cv::Range& ks) {
    cv::Mat diff;
    std::vector<std::uint16_t> column(static_cast<std::size_t>(w + 2 * bx));
    for (int k = ks.start; k < ks.end; ++k) {
      const cv::Rect area(pad - bx, pad - bx, w + 2 * bx, h + 2 * bx);
      cv::absdiff(padded(area), padded(area + off[k]), diff);
      sums[k].create(h, w, CV_16UC1);
      // __restrict: a uint8 pointer may alias anything, which would stop the vectoriser.
      std::uint16_t* __restrict col = column.data();
      for (int y = 0; y < h; ++y) {
        std::fill(column.begin(), column.end(), std::uint16_t{0});
        for (int dy = 0; dy < span; ++dy) {
          const std::uint8_t* __restrict d = diff.ptr<std::uint8_t>(y + dy);
          for (int x = 0; x < w + 2 * bx; ++x) col[x] = static_cast<std::uint16_t>(col[x] + d[x]);
        }
        std::uint16_t* __restrict o = sums[k].ptr<std::uint16_t>(y);
        std::fill(o, o + w, std::uint16_t{0});
        for (int dx = 0; dx < span; ++dx)
          for (int x = 0; x < w; ++x) o[x] = static_cast<std::uint16_t>(o[x] + col[x + dx]);
      }
    }
  });
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      std::uint64_t* o = out.bits.data() + static_cast<std::size_t>(y) * w;
      std::fill(o, o + w, std::uint64_t{0});
      for (int k = 0; k < kOffsets; ++k)
        for (int j = 0; j < 4; ++j) {
          const std::uint16_t* a = sums[k].ptr<std::uint16_t>(y);
          const std::uint16_t* b = sums[(k + j + 1) % kOffsets].ptr<std::uint16_t>(y);
          const int bit = 4 * k + j;
          for (int x = 0; x < w; ++x) o[x] |= static_cast<std::uint64_t>(a[x] < b[x]) << bit;
        }
    }
  });
}

}  // namespace msstereo
