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
