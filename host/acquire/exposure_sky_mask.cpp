// The sky left out of the exposure measure: the pipeline's mask without its edge test. That test
// keeps a post's top against the sky out of the sky for matching; for exposure the bright band
// along the horizon it would add back is better left out with the sky.
#include "msstereo/exposure_control.hpp"
#include "msstereo/preprocess.hpp"

namespace msstereo {

cv::Mat exposureSkyMask(const cv::Mat& rgb8, const SkyConfig& sky) {
  SkyConfig config = sky;
  config.edge_max = 0;
  return computeSkyMask(rgb8, config);
}

}  // namespace msstereo
