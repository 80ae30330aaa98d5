// computeSuperpixelStats as first written (kept here, unchanged, as the reference of the parity
// tests).
#pragma once

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo::test {

// The statistics as first written: doubles per pixel, cos/sin per pixel, neighbours collected
// per boundary pixel.
inline msstereo::SuperpixelStats referenceStats(const msstereo::Superpixels& sp,
                                                const cv::Mat& rgb8) {
  const int n = sp.count;
  msstereo::SuperpixelStats s;
  s.pixel_count.assign(n, 0);
  s.mean_bgr.assign(n, cv::Vec3f(0, 0, 0));
  s.color_variance.assign(n, 0.f);
  s.mean_hue.assign(n, 0.f);
  s.hue_concentration.assign(n, 0.f);
  s.neighbours.assign(n, {});
  cv::Mat hsv;
  cv::cvtColor(rgb8, hsv, cv::COLOR_BGR2HSV_FULL);
  std::vector<cv::Vec3d> sum(n, cv::Vec3d(0, 0, 0)), sq(n, cv::Vec3d(0, 0, 0));
  std::vector<double> hc(n, 0.0), hs(n, 0.0);
  for (int y = 0; y < rgb8.rows; ++y)
    for (int x = 0; x < rgb8.cols; ++x) {
      const int k = sp.labels.at<int>(y, x);
      const cv::Vec3b c = rgb8.at<cv::Vec3b>(y, x), h = hsv.at<cv::Vec3b>(y, x);
      ++s.pixel_count[k];
      for (int ch = 0; ch < 3; ++ch) sum[k][ch] += c[ch], sq[k][ch] += double(c[ch]) * c[ch];
      const double angle = h[0] * (2.0 * M_PI / 256.0), sat = h[1] / 255.0;
      hc[k] += sat * std::cos(angle);
      hs[k] += sat * std::sin(angle);
      for (const cv::Point o : {cv::Point(1, 0), cv::Point(0, 1)}) {
        if (x + o.x >= rgb8.cols || y + o.y >= rgb8.rows) continue;
        const int m = sp.labels.at<int>(y + o.y, x + o.x);
        if (m != k) s.neighbours[k].push_back(m), s.neighbours[m].push_back(k);
      }
    }
  for (int k = 0; k < n; ++k) {
    auto& nb = s.neighbours[k];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    const double cnt = std::max(1, s.pixel_count[k]);
    double var = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double m = sum[k][ch] / cnt;
      s.mean_bgr[k][ch] = static_cast<float>(m);
      var += std::max(0.0, sq[k][ch] / cnt - m * m);
    }
    s.color_variance[k] = static_cast<float>(var / 3.0);
    double deg = std::atan2(hs[k], hc[k]) * 180.0 / M_PI;
    if (deg < 0) deg += 360.0;
    s.mean_hue[k] = static_cast<float>(deg);
    s.hue_concentration[k] = static_cast<float>(std::hypot(hc[k], hs[k]) / cnt);
  }
  return s;
}

}  // namespace msstereo::test
