// generateStatisticsForSuperpixels of Algorithm 2: mean and variance of colour, pixel count and
// adjacency, plus the mean hue the first refinement compares (circular mean, since hue wraps).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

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
  std::vector<cv::Vec3d> sum(n, cv::Vec3d(0, 0, 0)), sum_sq(n, cv::Vec3d(0, 0, 0));
  std::vector<double> hue_c(n, 0.0), hue_s(n, 0.0);
  const cv::Mat& labels = superpixels.labels;
  for (int y = 0; y < rgb8.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* below = y + 1 < rgb8.rows ? labels.ptr<int>(y + 1) : nullptr;
    const cv::Vec3b* c = rgb8.ptr<cv::Vec3b>(y);
    const cv::Vec3b* hv = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < rgb8.cols; ++x) {
      const int k = l[x];
      ++s.pixel_count[k];
      for (int ch = 0; ch < 3; ++ch) {
        sum[k][ch] += c[x][ch];
        sum_sq[k][ch] += double(c[x][ch]) * c[x][ch];
      }
      // Hue of grey pixels is meaningless; weight each pixel's hue vector by its saturation.
      const double angle = hv[x][0] * (2.0 * M_PI / 256.0), sat = hv[x][1] / 255.0;
      hue_c[k] += sat * std::cos(angle);
      hue_s[k] += sat * std::sin(angle);
      if (x + 1 < rgb8.cols && l[x + 1] != k) {
        s.neighbours[k].push_back(l[x + 1]);
        s.neighbours[l[x + 1]].push_back(k);
      }
      if (below && below[x] != k) {
        s.neighbours[k].push_back(below[x]);
        s.neighbours[below[x]].push_back(k);
      }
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
      var += std::max(0.0, sum_sq[k][ch] / cnt - m * m);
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
