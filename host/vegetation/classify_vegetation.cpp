// Thresholding the NDVI into vegetation / non-vegetation (paper, Section III-C).
#include <opencv2/core/utility.hpp>

#include <cmath>

#include "msstereo/vegetation.hpp"

namespace msstereo {

cv::Mat classifyVegetation(const cv::Mat& ndvi, const cv::Mat& sky, double threshold) {
  CV_Assert(ndvi.type() == CV_32FC1);
  // Compared in float, the type of the NDVI values: a value printed as the threshold is not above
  // it.
  const float limit = static_cast<float>(threshold);
  cv::Mat classes(ndvi.size(), CV_8UC1);
  cv::parallel_for_(cv::Range(0, ndvi.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* v = ndvi.ptr<float>(y);
      const std::uint8_t* s = sky.empty() ? nullptr : sky.ptr<std::uint8_t>(y);
      std::uint8_t* o = classes.ptr<std::uint8_t>(y);
      for (int x = 0; x < ndvi.cols; ++x) {
        if (s && s[x])
          o[x] = kClassSky;
        else if (std::isnan(v[x]))
          o[x] = kClassUnknown;
        else
          o[x] = v[x] > limit ? kClassVegetation : kClassNonVegetation;
      }
    }
  });
  return classes;
}

}  // namespace msstereo
