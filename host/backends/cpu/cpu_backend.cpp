// The "cpu" backend: the reference stages themselves (OpenCV threads). It is the specification
// the other backends are tested against, so it adds nothing of its own.
#include "backends/backend_internal.hpp"
#include "msstereo/preprocess.hpp"

namespace msstereo::backends {
namespace {

class CpuBackend final : public ComputeBackend {
 public:
  std::string name() const override { return "cpu"; }
  std::string deviceDescription() const override { return "CPU reference (OpenCV threads)"; }
  // The reference functions are qualified: the members of the same names would hide them.
  void medianFilter(const cv::Mat& image8, int ksize, cv::Mat& out) override {
    out = msstereo::medianFilter(image8, ksize).clone();  // a copy, as the device backends return
  }
  void laplaceEdges(const cv::Mat& gray8, cv::Mat& out) override {
    out = msstereo::laplaceEdges(gray8);
  }
  void robinsonEdges(const cv::Mat& gray8, cv::Mat& out) override {
    out = msstereo::robinsonEdges(gray8);
  }
  void computeDescriptors(const cv::Mat& edges16, const SamplingPattern& pattern,
                          DescriptorImage& out) override {
    msstereo::computeDescriptors(edges16, pattern, out);
  }
  void prematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                     const DescriptorImage& other_local, const DescriptorImage& other_area,
                     int max_disparity, double local_weight, bool rgb_is_left,
                     CostVolume& out) override {
    msstereo::prematchCosts(ref_local, ref_area, other_local, other_area, max_disparity,
                            local_weight, rgb_is_left, out);
  }
  void parabolaInputs(const cv::Mat& coarse_disparity, const CostVolume& costs, int radius,
                      cv::Mat& out) override {
    msstereo::parabolaInputs(coarse_disparity, costs, radius, out);
  }
};

}  // namespace

std::unique_ptr<ComputeBackend> makeCpuBackend() {
  return std::make_unique<CpuBackend>();
}

}  // namespace msstereo::backends
