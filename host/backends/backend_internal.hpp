// What the backend factory (create_backend.cpp) needs from each backend folder. Not public: the
// API is include/msstereo/backend.hpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "msstereo/backend.hpp"
#include "msstereo/matching.hpp"

namespace msstereo::backends {

std::unique_ptr<ComputeBackend> makeCpuBackend();

/// Lower-case copy (device names are matched case-insensitively).
std::string lowerCase(std::string s);

/// Index of the device `selector` picks among `names` (see createBackend), or -1. `api` and
/// `names` only go into the error message thrown when a non-empty selector matches nothing.
int selectDevice(const std::string& api, const std::vector<std::string>& names,
                 const std::string& selector);

#ifdef MSSTEREO_WITH_OPENCL
/// gpu_only: only devices of type GPU are candidates ("auto").
std::unique_ptr<ComputeBackend> makeOpenclBackend(const std::string& selector, bool gpu_only);
void listOpenclDevices(std::vector<DeviceInfo>& out, std::vector<std::string>* problems);
#endif

#ifdef MSSTEREO_WITH_VULKAN
/// gpu_only: only discrete and integrated GPUs are candidates ("auto").
std::unique_ptr<ComputeBackend> makeVulkanBackend(const std::string& selector, bool gpu_only);
void listVulkanDevices(std::vector<DeviceInfo>& out, std::vector<std::string>* problems);
#endif

/// Checks a median call's arguments as medianFilter does and gives `out` the input's size and type
/// (continuous); returns the input as one continuous block. Returns an empty image when nothing
/// is left to do: an empty input, or ksize 0 or 1 (then `out` is a copy of the input).
inline cv::Mat prepareMedian(const cv::Mat& image8, int ksize, cv::Mat& out) {
  CV_Assert(image8.depth() == CV_8U && (image8.channels() == 1 || image8.channels() == 3));
  CV_Assert(ksize >= 0 && ksize <= 7 && (ksize <= 1 || ksize % 2 == 1));
  if (ksize <= 1 || image8.empty()) {
    image8.copyTo(out);
    return cv::Mat();
  }
  if (!out.isContinuous() || out.data == image8.data) out.release();
  out.create(image8.size(), image8.type());
  return image8.isContinuous() ? image8 : image8.clone();
}

/// Checks a parabolaInputs call's arguments and gives `out` its size (CV_16SC4, continuous, as the
/// kernels write it in one piece); returns the coarse map as one continuous block.
inline cv::Mat prepareParabolaInputs(const CostVolume& v, const cv::Mat& coarse_disparity,
                                     int radius, cv::Mat& out) {
  CV_Assert(coarse_disparity.type() == CV_32FC1 && coarse_disparity.cols == v.width &&
            coarse_disparity.rows == v.height && radius >= 0);
  if (!out.isContinuous()) out.release();
  out.create(coarse_disparity.size(), CV_16SC4);
  return coarse_disparity.isContinuous() ? coarse_disparity : coarse_disparity.clone();
}

/// Sizes `v` for a frame of ref_width x ref_height pixels and disparities 0..max_disparity, reusing
/// its storage; returns the number of pixels. Shared by the device backends' prematch.
inline std::size_t shapeCostVolume(CostVolume& v, int ref_width, int ref_height,
                                   int max_disparity) {
  v.width = ref_width;
  v.height = ref_height;
  v.disparities = max_disparity + 1;
  const std::size_t n = static_cast<std::size_t>(v.width) * v.height;
  v.cost.resize(n * v.disparities);
  return n;
}

}  // namespace msstereo::backends
