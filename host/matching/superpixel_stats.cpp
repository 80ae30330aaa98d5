// generateStatisticsForSuperpixels of Algorithm 2: mean and variance of colour, pixel count and
// adjacency, plus the mean hue the first refinement compares (circular mean, since hue wraps).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "msstereo/matching.hpp"

namespace msstereo {

SuperpixelStats computeSuperpixelStats(const Superpixels& superpixels, const cv::Mat& rgb8) {
  CV_Assert(rgb8.type() == CV_8UC3 && rgb8.size() == superpixels.labels.size());
  const int n = superpixels.count;
  SuperpixelStats s;
  s.pixel_count.assign(n, 0);
  s.mean_bgr.assign(n, cv::Vec3f(0, 0, 0));
  s.color_variance.assign(n, 0.f);
  s.mean_hue.assign(n, 0.f);
  s.hue_concentration.assign(n, 0.f);
  s.neighbours.assign(n, {});

  cv::Mat hsv;
  cv::cvtColor(rgb8, hsv, cv::COLOR_BGR2HSV_FULL);  // hue 0..255 for the full circle
  // One pass over the pixels. Colour sums are integers (exact in any order); the hue vectors are
  // doubles summed in raster order, with cos/sin of the 256 possible hues from a table (the same
  // values the per-pixel calls gave, at a fraction of the cost).
  std::vector<std::int64_t> sum(3 * static_cast<std::size_t>(n), 0), sum_sq(sum.size(), 0);
  std::vector<double> hue_c(n, 0.0), hue_s(n, 0.0);
  double cos_tab[256], sin_tab[256];
  for (int h = 0; h < 256; ++h) {
    const double angle = h * (2.0 * M_PI / 256.0);
    cos_tab[h] = std::cos(angle);
    sin_tab[h] = std::sin(angle);
  }
  const cv::Mat& labels = superpixels.labels;
  // A boundary repeats the same neighbour along its length; comparing with the last one added
  // keeps the lists short before the sort below.
  auto addNeighbour = [&](int a, int b) {
    auto& na = s.neighbours[a];
    if (na.empty() || na.back() != b) na.push_back(b);
    auto& nb = s.neighbours[b];
    if (nb.empty() || nb.back() != a) nb.push_back(a);
  };
  for (int y = 0; y < rgb8.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* below = y + 1 < rgb8.rows ? labels.ptr<int>(y + 1) : nullptr;
    const std::uint8_t* c = rgb8.ptr<std::uint8_t>(y);
    const std::uint8_t* hv = hsv.ptr<std::uint8_t>(y);
    for (int x = 0; x < rgb8.cols; ++x) {
      const int k = l[x];
      ++s.pixel_count[k];
      std::int64_t* sk = &sum[3 * static_cast<std::size_t>(k)];
      std::int64_t* qk = &sum_sq[3 * static_cast<std::size_t>(k)];
      for (int ch = 0; ch < 3; ++ch) {
        const int v = c[3 * x + ch];
        sk[ch] += v;
        qk[ch] += v * v;
      }
      // Hue of grey pixels is meaningless; weight each pixel's hue vector by its saturation.
      const double sat = hv[3 * x + 1] / 255.0;
      hue_c[k] += sat * cos_tab[hv[3 * x]];
      hue_s[k] += sat * sin_tab[hv[3 * x]];
      if (x + 1 < rgb8.cols && l[x + 1] != k) addNeighbour(k, l[x + 1]);
      if (below && below[x] != k) addNeighbour(k, below[x]);
    }
  }
  for (int k = 0; k < n; ++k) {
    auto& nb = s.neighbours[k];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    const double cnt = std::max(1, s.pixel_count[k]);
    double var = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double m = static_cast<double>(sum[3 * k + ch]) / cnt;
      s.mean_bgr[k][ch] = static_cast<float>(m);
      var += std::max(0.0, static_cast<double>(sum_sq[3 * k + ch]) / cnt - m * m);
    }
    s.color_variance[k] = static_cast<float>(var / 3.0);
    double deg = std::atan2(hue_s[k], hue_c[k]) * 180.0 / M_PI;
    if (deg < 0) deg += 360.0;
    s.mean_hue[k] = static_cast<float>(deg);
    s.hue_concentration[k] = static_cast<float>(std::hypot(hue_c[k], hue_s[k]) / cnt);
  }
  return s;
}

}  // namespace msstereo
