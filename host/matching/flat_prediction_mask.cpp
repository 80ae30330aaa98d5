// Where the colour model's NIR image has lost the texture the RGB view shows. The model is one
// quadratic of the colour for the whole frame, fitted where pixels already match; a material it
// was not fitted on (a thin gray rod is a few thousand of a million pixels) or a metamer (a gray
// rod and a dark green hedge the model maps to about the same NIR) comes out flat, and the
// prediction's half of the descriptor then describes noise. There the gray image's structure is
// the better guess of the NIR view's, so the pipeline gives those pixels all of the gray image's
// bits. Measured (README, "Where the prediction is flat"): the simulator's rods in grass
// (tall-grass-occlusion, seeds 1 / 7) 53.5 / 62.6 -> 60.7 / 73.7 % within 2 px at ratio 0.3.
//
// Each image's local standard deviation is divided by its median over the frame, so the two
// bands' overall contrast (and the model's gain) does not decide; the median is taken over every
// fourth pixel of every fourth row. Computed on variances (the same test squared).
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

constexpr int kMedianStride = 4;

// Mean and mean square over a (2 radius + 1)^2 box (border: reflected), CV_32FC1 each.
struct BoxMoments {
  cv::Mat mean, mean_sq;
};

// The local variance from the moments, CV_32FC1. Variances, not deviations: the test compares
// them squared, and the median of the variances is the square of the deviations' median.
cv::Mat localVariance(const BoxMoments& m) {
  cv::Mat variance(m.mean.size(), CV_32FC1);
  cv::parallel_for_(cv::Range(0, variance.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* a = m.mean.ptr<float>(y);
      const float* q = m.mean_sq.ptr<float>(y);
      float* v = variance.ptr<float>(y);
      for (int x = 0; x < variance.cols; ++x) v[x] = std::max(q[x] - a[x] * a[x], 0.f);
    }
  });
  return variance;
}

// The median of every kMedianStride-th value of every kMedianStride-th row, at least `floor`.
float sampledMedian(const cv::Mat& values, float floor) {
  std::vector<float> v;
  v.reserve(static_cast<std::size_t>((values.rows + kMedianStride - 1) / kMedianStride) *
            ((values.cols + kMedianStride - 1) / kMedianStride));
  for (int y = 0; y < values.rows; y += kMedianStride) {
    const float* p = values.ptr<float>(y);
    for (int x = 0; x < values.cols; x += kMedianStride) v.push_back(p[x]);
  }
  if (v.empty()) return floor;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return std::max(v[v.size() / 2], floor);
}

}  // namespace

cv::Mat flatPredictionMask(const cv::Mat& predicted8, const cv::Mat& gray8, int radius,
                           double ratio) {
  if (predicted8.type() != CV_8UC1 || gray8.type() != CV_8UC1 || predicted8.size() != gray8.size())
    throw std::invalid_argument(
        "flatPredictionMask: predicted8 and gray8 must be CV_8UC1 images of one size");
  if (radius < 1) throw std::invalid_argument("flatPredictionMask: radius must be >= 1");
  if (!(ratio >= 0.0) || !std::isfinite(ratio))
    throw std::invalid_argument("flatPredictionMask: ratio must be a finite number >= 0");
  cv::Mat mask(predicted8.size(), CV_8UC1, cv::Scalar(0));
  if (ratio == 0.0 || predicted8.empty()) return mask;
  // The four box filters side by side (measured at 1280x1024: the mask took 9-12 ms with them
  // one after another, 5 ms so).
  const cv::Size box(2 * radius + 1, 2 * radius + 1);
  BoxMoments mp, mg;
  // Allocated here, on the calling thread, so the pipeline's next frame gets the same blocks
  // back; made by the tasks, they came from whichever worker ran them, and every frame that
  // split the tasks differently page-faulted fresh ones (the colour model took 30 or 40 ms
  // from frame to frame at 1280x1024).
  for (cv::Mat* m : {&mp.mean, &mp.mean_sq, &mg.mean, &mg.mean_sq})
    m->create(predicted8.size(), CV_32FC1);
  cv::parallel_for_(cv::Range(0, 4), [&](const cv::Range& tasks) {
    for (int t = tasks.start; t < tasks.end; ++t) {
      const cv::Mat& image = t < 2 ? predicted8 : gray8;
      BoxMoments& m = t < 2 ? mp : mg;
      if (t % 2 == 0)
        cv::boxFilter(image, m.mean, CV_32F, box);
      else
        cv::sqrBoxFilter(image, m.mean_sq, CV_32F, box);
    }
  });
  const cv::Mat vp = localVariance(mp), vg = localVariance(mg);
  // Below a hundredth of a gray level (deviation) the image is flat everywhere; the floor keeps
  // the normalisation finite.
  constexpr float kFloor = 1e-4f;
  const float np = sampledMedian(vp, kFloor), ng = sampledMedian(vg, kFloor);
  // deviation_p / sqrt(np) < ratio * deviation_g / sqrt(ng), squared.
  const float scale = static_cast<float>(ratio * ratio) * np / ng;
  cv::parallel_for_(cv::Range(0, mask.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* p = vp.ptr<float>(y);
      const float* g = vg.ptr<float>(y);
      std::uint8_t* m = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < mask.cols; ++x) m[x] = p[x] < scale * g[x] ? 255 : 0;
    }
  });
  return mask;
}

}  // namespace msstereo
