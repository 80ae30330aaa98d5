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
  void median(const cv::Mat& image8, int ksize, cv::Mat& out) override {
    out = medianFilter(image8, ksize).clone();  // a copy, as the device backends return
  }
  void edges(const cv::Mat& gray8, cv::Mat& laplace16, cv::Mat& robinson16) override {
    laplace16 = laplaceEdges(gray8);
    robinson16 = robinsonEdges(gray8);
  }
  void descriptors(const cv::Mat& edges16, const SamplingPattern& pattern,
                   DescriptorImage& out) override {
    computeDescriptors(edges16, pattern, out);
  }
  void parabolaInputs(const CostVolume& costs, const cv::Mat& coarse_disparity, int radius,
                      cv::Mat& out) override {
    msstereo::parabolaInputs(coarse_disparity, costs, radius, out);
  }
  void prematch(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                const DescriptorImage& other_local, const DescriptorImage& other_area,
                int max_disparity, double local_weight, bool rgb_is_left,
                CostVolume& out) override {
    prematchCosts(ref_local, ref_area, other_local, other_area, max_disparity, local_weight,
                  rgb_is_left, out);
  }
};

}  // namespace

std::unique_ptr<ComputeBackend> makeCpuBackend() {
  return std::make_unique<CpuBackend>();
}

}  // namespace msstereo::backends
