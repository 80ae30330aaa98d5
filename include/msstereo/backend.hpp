// Compute backends for the data-parallel front of the matcher: the median filter of the
// enhancement, the Laplace and Robinson edge images, the binary descriptors, the Hamming
// pre-matching and the integer search of the subpixel stage (the parabola inputs). The CPU
// reference stages (preprocess.hpp, matching.hpp) are the specification: every backend returns the
// same integers, element for element (tests/test_backend_parity.cpp holds them to it).
//
// Backends: "cpu" (the reference functions themselves), "opencl" (OpenCL 1.2 C kernels, e.g. PoCL
// on the CPU or a GPU driver), "vulkan" (GLSL compute shaders as SPIR-V, e.g. Mesa lavapipe or
// the NVIDIA driver on a Jetson) and "auto", which takes the first of
//   1. an OpenCL device of type GPU,
//   2. a Vulkan physical device of type discrete or integrated GPU,
//   3. the CPU reference,
// skipping a candidate whose set-up fails (driver missing, kernel build failure). CPU
// implementations of OpenCL and Vulkan (PoCL, lavapipe) are never picked by "auto": on the CPU
// the reference stages with OpenCV's threads are the natural choice; name them explicitly.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {

/// One kernel back end. Created once (programs and shaders are built in the factory), then
/// called per frame; device buffers are kept and reused while the image size stays the same.
/// Not thread-safe: one backend per thread.
class ComputeBackend {
 public:
  virtual ~ComputeBackend() = default;

  /// "cpu", "opencl" or "vulkan".
  virtual std::string name() const = 0;
  /// Human-readable device, e.g. "OpenCL: pthread-skylake (Portable Computing Language)".
  virtual std::string deviceDescription() const = 0;

  // Each kernel has the name of its reference function (preprocess.hpp, matching.hpp) and takes
  // the same arguments in the same order, with the output last.

  /// medianFilter, the filter half of enhanceImage, of an 8-bit 1- or 3-channel image with an odd
  /// ksize of 3..7 (0 or 1: a copy).
  virtual void medianFilter(const cv::Mat& image8, int ksize, cv::Mat& out) = 0;

  /// laplaceEdges of an 8-bit gray image (CV_8UC1 -> CV_16UC1), into a new matrix.
  virtual void laplaceEdges(const cv::Mat& gray8, cv::Mat& out) = 0;
  /// robinsonEdges of an 8-bit gray image (CV_8UC1 -> CV_16UC1), into a new matrix.
  virtual void robinsonEdges(const cv::Mat& gray8, cv::Mat& out) = 0;

  /// computeDescriptors of a CV_16UC1 edge image into `out`, whose storage is reused when the
  /// size is unchanged (a fresh 10 MB image per call costs page faults on every frame).
  virtual void computeDescriptors(const cv::Mat& edges16, const SamplingPattern& pattern,
                                  DescriptorImage& out) = 0;
  /// The same, into a new image.
  DescriptorImage computeDescriptors(const cv::Mat& edges16, const SamplingPattern& pattern) {
    DescriptorImage out;
    computeDescriptors(edges16, pattern, out);
    return out;
  }

  /// prematchCosts; `out` is resized only when its size changes.
  virtual void prematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                             const DescriptorImage& other_local, const DescriptorImage& other_area,
                             int max_disparity, double local_weight, bool rgb_is_left,
                             CostVolume& out) = 0;

  /// parabolaInputs of a cost volume around a CV_32FC1 coarse disparity map; `out` (CV_16SC4) is
  /// reallocated only when its size changes.
  virtual void parabolaInputs(const cv::Mat& coarse_disparity, const CostVolume& costs, int radius,
                              cv::Mat& out) = 0;
};

/// Creates a backend by name (cpu | opencl | vulkan | auto). `device` selects the device of the
/// API: empty = the first one, a number = its index in listDevices() order for that API, anything
/// else = the first device whose name contains it (case-insensitive). Throws InputError with a
/// message saying what is missing: an unknown or not-built backend, no platform / driver, no
/// (matching) device, a kernel build failure (with the compiler's log).
std::unique_ptr<ComputeBackend> createBackend(const std::string& name,
                                              const std::string& device = "");

/// Backend names accepted by createBackend in this build ("cpu", "auto" and the built APIs).
std::vector<std::string> builtBackends();

/// A compute device found by listDevices.
struct DeviceInfo {
  std::string api;  ///< "opencl" or "vulkan"
  int index = 0;    ///< index within the API (what --device N selects)
  std::string name;
  std::string type;                     ///< "gpu", "integrated-gpu", "cpu", "accelerator", "other"
  std::string driver;                   ///< platform name / driver version
  std::size_t max_work_group_size = 0;  ///< invocations per work group
  std::uint64_t global_memory = 0;      ///< bytes (Vulkan: largest device-local heap)
  std::uint64_t local_memory = 0;       ///< bytes of local / shared memory per work group
  std::uint64_t max_allocation = 0;     ///< OpenCL max alloc size; Vulkan maxStorageBufferRange
};

/// Every device of every built API. Never throws: an API without driver adds nothing and its
/// reason goes into `problems` (when given).
std::vector<DeviceInfo> listDevices(std::vector<std::string>* problems = nullptr);

}  // namespace msstereo
