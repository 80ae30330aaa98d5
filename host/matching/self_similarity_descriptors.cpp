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

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "matching/descriptor_words.hpp"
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

namespace {

// o[x] = col[x] + ... + col[x + Span - 1] (16-bit wrap-around, exact as the sums fit), in one
// pass: a copy and Span - 1 passes adding into o cost a load and a store of o each.
template <int Span>
void boxRowSumsOf(const std::uint16_t* __restrict col, std::uint16_t* __restrict o, int w) {
  for (int x = 0; x < w; ++x) {
    std::uint16_t v = col[x];
    for (int dx = 1; dx < Span; ++dx) v = static_cast<std::uint16_t>(v + col[x + dx]);
    o[x] = v;
  }
}

void boxRowSums(const std::uint16_t* col, std::uint16_t* o, int w, int span) {
  switch (span) {  // 2 * box_radius + 1, box_radius 0..3
    case 1:
      return boxRowSumsOf<1>(col, o, w);
    case 3:
      return boxRowSumsOf<3>(col, o, w);
    case 5:
      return boxRowSumsOf<5>(col, o, w);
    case 7:
      return boxRowSumsOf<7>(col, o, w);
    default:
      throw std::logic_error("selfSimilarityDescriptors: box span must be 1, 3, 5 or 7");
  }
}

// Bits 16m .. 16m + 15 of a row's descriptors as one 16-bit word per pixel (descriptor_words.hpp),
// from the sums S_k of the row (kOffsets rows of w): S_k < S_(k + j + 1) for the offsets
// k = 4m .. 4m + 3 and j = 0..3. One pass per word (second_cost took 12.2 ms at 1280x1024 with
// a pass per bit into the 64-bit words, 5.7 ms so, with boxRowSums).
void comparisonWord(const std::uint16_t* sums, int w, int m, std::uint16_t* __restrict word) {
  const auto row = [&](int i) {
    return sums + static_cast<std::size_t>((4 * m + i) % kOffsets) * w;
  };
  const std::uint16_t* __restrict s0 = row(0);
  const std::uint16_t* __restrict s1 = row(1);
  const std::uint16_t* __restrict s2 = row(2);
  const std::uint16_t* __restrict s3 = row(3);
  const std::uint16_t* __restrict s4 = row(4);
  const std::uint16_t* __restrict s5 = row(5);
  const std::uint16_t* __restrict s6 = row(6);
  const std::uint16_t* __restrict s7 = row(7);
  for (int x = 0; x < w; ++x) {
    const std::uint16_t v[8] = {s0[x], s1[x], s2[x], s3[x], s4[x], s5[x], s6[x], s7[x]};
    std::uint16_t bits = 0;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j)
        bits |= v[k] < v[k + j + 1] ? static_cast<std::uint16_t>(1u << (4 * k + j)) : 0;
    word[x] = bits;
  }
}

}  // namespace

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
  // Row r of the box sums' input (r = 0 .. h + 2b - 1, column 0 = image column -b) and the same
  // row moved by offset k: |a[x] - b[x]| is the term of S_k.
  const int cols = w + 2 * bx;
  auto rowAt = [&](int r) { return padded.ptr<std::uint8_t>(pad - bx + r) + (pad - bx); };
  auto movedAt = [&](int k, int r) {
    return padded.ptr<std::uint8_t>(pad - bx + r + off[k].y) + (pad - bx + off[k].x);
  };
  // Row by row, all 16 sums of a row at once, so nothing but the output leaves the cache.
  // S_k: (2b+1)^2 * 255 <= 12495 fits 16 bits; the column sums over the box's rows run down
  // the rows (add the row entering, subtract the one leaving; 16-bit wrap-around is exact since
  // the result fits), then each row sum adds span columns (vectorised adds). cv::boxFilter into
  // 16 bits measured 15x slower here.
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    std::vector<std::uint16_t> column(static_cast<std::size_t>(kOffsets) * cols);
    std::vector<std::uint16_t> sums(static_cast<std::size_t>(kOffsets) * w);
    std::vector<std::uint16_t> words(static_cast<std::size_t>(4) * w);
    for (int y = rows.start; y < rows.end; ++y) {
      for (int k = 0; k < kOffsets; ++k) {
        // __restrict: a uint8 pointer may alias anything, which would stop the vectoriser.
        std::uint16_t* __restrict col = column.data() + static_cast<std::size_t>(k) * cols;
        if (y == rows.start) {
          std::fill(col, col + cols, std::uint16_t{0});
          for (int r = y; r < y + span; ++r) {
            const std::uint8_t* __restrict a = rowAt(r);
            const std::uint8_t* __restrict b = movedAt(k, r);
            for (int x = 0; x < cols; ++x)
              col[x] = static_cast<std::uint16_t>(col[x] + std::abs(a[x] - b[x]));
          }
        } else {
          const std::uint8_t* __restrict a_in = rowAt(y + span - 1);
          const std::uint8_t* __restrict b_in = movedAt(k, y + span - 1);
          const std::uint8_t* __restrict a_out = rowAt(y - 1);
          const std::uint8_t* __restrict b_out = movedAt(k, y - 1);
          for (int x = 0; x < cols; ++x)
            col[x] = static_cast<std::uint16_t>(col[x] + std::abs(a_in[x] - b_in[x]) -
                                                std::abs(a_out[x] - b_out[x]));
        }
        boxRowSums(col, sums.data() + static_cast<std::size_t>(k) * w, w, span);
      }
      for (int m = 0; m < 4; ++m)
        comparisonWord(sums.data(), w, m, words.data() + static_cast<std::size_t>(m) * w);
      detail::joinDescriptorWords(words.data(), w,
                                  out.bits.data() + static_cast<std::size_t>(y) * w);
    }
  });
}

}  // namespace msstereo
