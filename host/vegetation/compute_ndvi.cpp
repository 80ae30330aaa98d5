// generateImageNDVI of Algorithm 2: the matcher tells which NIR pixel belongs to each RED pixel.
// The NIR value is interpolated linearly between the two pixels around the subpixel position.
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "msstereo/vegetation.hpp"

namespace msstereo {
namespace {

// One pass over the reference pixels; Red(y) and Nir(y) give a row reader returning 0..1 floats
// at a column, so the float and the raw 8/16-bit inputs share the arithmetic exactly.
template <typename RedRows, typename NirRows>
cv::Mat ndviPass(const cv::Mat& disparity, RedRows red_row, NirRows nir_row, bool rgb_is_left,
                 double min_signal) {
  cv::Mat ndvi(disparity.size(), CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int w = disparity.cols;
  const float sign = rgb_is_left ? -1.f : 1.f;
  const float floor_signal = static_cast<float>(min_signal);
  cv::parallel_for_(cv::Range(0, disparity.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* d = disparity.ptr<float>(y);
      const auto red = red_row(y);
      const auto nir = nir_row(y);
      float* o = ndvi.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        o[x] = nan;
        if (std::isnan(d[x])) continue;
        const float xn = static_cast<float>(x) + sign * d[x];
        if (xn < 0.f || xn > static_cast<float>(w - 1)) continue;
        const int x0 = static_cast<int>(std::floor(xn));
        const int x1 = std::min(x0 + 1, w - 1);
        const float t = xn - static_cast<float>(x0);
        const float n = (1.f - t) * nir(x0) + t * nir(x1);
        const float r = red(x);
        const float sum = n + r;
        if (sum < floor_signal) continue;
        o[x] = (n - r) / sum;
      }
    }
  });
  return ndvi;
}

// Reads channel `channel` of `channels` of a raw 8/16-bit row as v / full value, from a table of
// those quotients. A true division (not a multiply by the reciprocal) makes an 8-bit value v and
// its 16-bit form 257 v give the same float, so both file depths give identical NDVI; the table
// holds the same quotients, computed once per value instead of once per pixel.
template <typename T>
struct RawRow {
  const T* p;
  int channels, channel;
  const float* unit;
  float operator()(int x) const { return unit[p[x * channels + channel]]; }
};

// v / full value for every value of T.
template <typename T>
std::vector<float> unitTable(const cv::Mat& m) {
  const float full = m.depth() == CV_16U ? 65535.f : 255.f;
  std::vector<float> table(std::size_t{1} << (8 * sizeof(T)));
  for (std::size_t v = 0; v < table.size(); ++v) table[v] = static_cast<float>(v) / full;
  return table;
}

struct FloatRow {
  const float* p;
  float operator()(int x) const { return p[x]; }
};

template <typename T>
auto rawRows(const cv::Mat& m, int channel, const std::vector<float>& unit) {
  return [&m, channel, &unit](int y) {
    return RawRow<T>{m.ptr<T>(y), m.channels(), channel, unit.data()};
  };
}

template <typename T>
cv::Mat ndviWithRawRed(const cv::Mat& disparity, const cv::Mat& rgb, const cv::Mat& nir,
                       bool rgb_is_left, double min_signal) {
  const std::vector<float> red_unit = unitTable<T>(rgb);
  if (nir.depth() == CV_16U) {
    const std::vector<float> nir_unit = unitTable<std::uint16_t>(nir);
    return ndviPass(disparity, rawRows<T>(rgb, 2, red_unit),
                    rawRows<std::uint16_t>(nir, 0, nir_unit), rgb_is_left, min_signal);
  }
  const std::vector<float> nir_unit = unitTable<std::uint8_t>(nir);
  return ndviPass(disparity, rawRows<T>(rgb, 2, red_unit), rawRows<std::uint8_t>(nir, 0, nir_unit),
                  rgb_is_left, min_signal);
}

}  // namespace

cv::Mat computeNdvi(const cv::Mat& disparity, const cv::Mat& red01, const cv::Mat& nir01,
                    bool rgb_is_left, double min_signal) {
  CV_Assert(disparity.type() == CV_32FC1 && red01.type() == CV_32FC1 && nir01.type() == CV_32FC1);
  CV_Assert(disparity.size() == red01.size() && disparity.size() == nir01.size());
  auto floats = [](const cv::Mat& m) { return [&m](int y) { return FloatRow{m.ptr<float>(y)}; }; };
  return ndviPass(disparity, floats(red01), floats(nir01), rgb_is_left, min_signal);
}

cv::Mat computeNdviFromImages(const cv::Mat& disparity, const cv::Mat& rgb, const cv::Mat& nir,
                              bool rgb_is_left, double min_signal) {
  CV_Assert(disparity.type() == CV_32FC1);
  CV_Assert(rgb.channels() == 3 && (rgb.depth() == CV_8U || rgb.depth() == CV_16U));
  CV_Assert(nir.channels() == 1 && (nir.depth() == CV_8U || nir.depth() == CV_16U));
  CV_Assert(disparity.size() == rgb.size() && disparity.size() == nir.size());
  if (rgb.depth() == CV_16U)
    return ndviWithRawRed<std::uint16_t>(disparity, rgb, nir, rgb_is_left, min_signal);
  return ndviWithRawRed<std::uint8_t>(disparity, rgb, nir, rgb_is_left, min_signal);
}

}  // namespace msstereo
