// Sparsification curve of a confidence map (DESIGN.md, "Confidence"): the known pixels sorted
// by confidence, most confident first; bad-2 of the first k %. An honest confidence makes the
// curve fall as k falls. Pixels without an estimate rank last and count as bad, as in bad-2.
#include <algorithm>
#include <cmath>

#include "msstereo/evaluate.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

std::vector<SparsificationPoint> sparsificationCurve(const cv::Mat& estimate,
                                                     const cv::Mat& ground_truth,
                                                     const cv::Mat& confidence,
                                                     const cv::Mat& mask) {
  CV_Assert(estimate.type() == CV_32FC1 && ground_truth.type() == CV_32FC1 &&
            confidence.type() == CV_32FC1 && estimate.size() == ground_truth.size() &&
            confidence.size() == estimate.size() &&
            (mask.empty() || (mask.type() == CV_8UC1 && mask.size() == estimate.size())));
  std::vector<std::pair<float, bool>> px;  // (rank key, bad)
  for (int y = 0; y < estimate.rows; ++y)
    for (int x = 0; x < estimate.cols; ++x) {
      const float g = ground_truth.at<float>(y, x);
      if (!std::isfinite(g) || (!mask.empty() && !mask.at<std::uint8_t>(y, x))) continue;
      const float d = estimate.at<float>(y, x), c = confidence.at<float>(y, x);
      const bool has = std::isfinite(d);
      px.emplace_back(has && std::isfinite(c) ? c : -1.f, !has || std::fabs(d - g) > 2.f);
    }
  // Stable: equal confidences keep raster order, so the curve is the same on every run.
  std::stable_sort(px.begin(), px.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<SparsificationPoint> curve;
  long bad = 0;
  std::size_t taken = 0;
  for (int k = 10; k <= 100; k += 10) {
    const std::size_t n = px.size() * static_cast<std::size_t>(k) / 100;
    for (; taken < n; ++taken) bad += px[taken].second;
    curve.push_back({k, static_cast<long>(n), n > 0 ? 100.0 * bad / static_cast<double>(n) : 0.0});
  }
  return curve;
}

}  // namespace msstereo
