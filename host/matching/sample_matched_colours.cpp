// The (colour, NIR) pairs the colour model of the NIR band learns from: sparse reliable winners
// of the local costs. One pixel in 16 gives tens of thousands of pairs at 1280x1024 (about 30 000
// on a vineyard scene), far more than ten weights need: fitted on every second pixel of every
// second row (four times the pairs), the dev suite's means moved by 0.1 point at most, and the
// sampling took 31 ms instead of about 8 at 1280x1024.
#include <opencv2/core/utility.hpp>

#include <stdexcept>

#include "msstereo/matching.hpp"

namespace msstereo {

std::vector<ColourSample> sampleMatchedColours(const cv::Mat& rgb8, const cv::Mat& nir8,
                                               const CostVolume& costs, const cv::Mat& skip,
                                               bool rgb_is_left, double uniqueness,
                                               int lr_tolerance) {
  const cv::Size size(costs.width, costs.height);
  if (rgb8.type() != CV_8UC3 || nir8.type() != CV_8UC1 || rgb8.size() != size ||
      nir8.size() != size || (!skip.empty() && (skip.type() != CV_8UC1 || skip.size() != size)))
    throw std::invalid_argument(
        "sampleMatchedColours: rgb8 (8UC3), nir8 (8UC1) and skip (8UC1 or empty) must have the "
        "cost volume's size");
  // The winners of both views on the sampled rows, a whole row per pass (the other view's
  // winner along a diagonal of the volume, one pixel per disparity, cost as much per sample as
  // the whole row's vector pass) and their left-right check: the reliable match of
  // reliableMatchAt, for all samples at once.
  const PixelWinners winners = pixelWinnersOfRows(costs, rgb_is_left, kColourSampleStride);
  const cv::Mat consistent = leftRightConsistent(winners, rgb_is_left, lr_tolerance);
  const int rows = winners.disparity.rows;
  std::vector<std::vector<ColourSample>> per_row(rows);
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      const int y = r * kColourSampleStride;
      const cv::Vec3b* colour = rgb8.ptr<cv::Vec3b>(y);
      const std::uint8_t* nir = nir8.ptr<std::uint8_t>(y);
      const std::uint8_t* s = skip.empty() ? nullptr : skip.ptr<std::uint8_t>(y);
      const short* win = winners.disparity.ptr<short>(r);
      const float* margin = winners.margin.ptr<float>(r);
      const std::uint8_t* checked = consistent.ptr<std::uint8_t>(r);
      for (int x = 0; x < size.width; x += kColourSampleStride) {
        // Consistent: a winner whose match is inside the NIR image and agrees with it.
        if ((s && s[x]) || !checked[x] || margin[x] < uniqueness) continue;
        const int xo = rgb_is_left ? x - win[x] : x + win[x];
        const cv::Vec3b& c = colour[x];
        per_row[r].push_back({c[0], c[1], c[2], nir[xo]});
      }
    }
  });
  std::vector<ColourSample> out;
  std::size_t total = 0;
  for (const auto& row : per_row) total += row.size();
  out.reserve(total);
  for (const auto& row : per_row) out.insert(out.end(), row.begin(), row.end());
  return out;
}

}  // namespace msstereo
