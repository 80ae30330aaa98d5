// What the backend factory (create_backend.cpp) needs from each backend folder. Not public: the
// API is include/msstereo/backend.hpp.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "matching/fused_prematch_checks.hpp"
#include "msstereo/backend.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/types.hpp"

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

/// The kernels of the device backends, one per reference function (laplaceEdges, robinsonEdges,
/// computeDescriptors, prematchCosts, parabolaInputs, medianFilter, fusedPrematchCosts). Each
/// device backend has a kernel table indexed by it: the kernel's name and code, its buffers and
/// parameters; the table drives the kernels' creation and teardown.
enum class KernelId : int {
  kLaplace,
  kRobinson,
  kDescriptors,
  kPrematch,
  kParabolaInputs,
  kMedian,
  kFusedPrematch
};
constexpr int kKernelCount = 7;
constexpr int kernelIndex(KernelId id) {
  return static_cast<int>(id);
}

/// True when table[i].id is KernelId i for every kernel: a table indexed by KernelId must list the
/// kernels in its order (checked by static_assert in each backend).
template <class Spec, std::size_t N>
constexpr bool inKernelOrder(const Spec (&table)[N]) {
  if (N != static_cast<std::size_t>(kKernelCount)) return false;
  for (std::size_t i = 0; i < N; ++i)
    if (kernelIndex(table[i].id) != static_cast<int>(i)) return false;
  return true;
}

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
inline cv::Mat prepareParabolaInputs(const cv::Mat& coarse_disparity, const CostVolume& v,
                                     int radius, cv::Mat& out) {
  CV_Assert(coarse_disparity.type() == CV_32FC1 && coarse_disparity.cols == v.width &&
            coarse_disparity.rows == v.height && radius >= 0);
  if (!out.isContinuous()) out.release();
  out.create(coarse_disparity.size(), CV_16SC4);
  return coarse_disparity.isContinuous() ? coarse_disparity : coarse_disparity.clone();
}

/// Sizes `v` for a prematchCosts call (the size of ref_local = inputs[0], disparities
/// 0..max_disparity), reusing its storage, and checks that the four descriptor images have that
/// size; returns the number of pixels.
inline std::size_t preparePrematchCosts(const DescriptorImage* const (&inputs)[4],
                                        int max_disparity, CostVolume& v) {
  CV_Assert(max_disparity >= 0);
  v.width = inputs[0]->width;
  v.height = inputs[0]->height;
  v.disparities = max_disparity + 1;
  const std::size_t n = static_cast<std::size_t>(v.width) * v.height;
  v.cost.resize(n * v.disparities);
  if (n > 0)
    for (const DescriptorImage* d : inputs) CV_Assert(d->width == v.width && d->height == v.height);
  return n;
}

/// Largest cost-volume tile in device memory: under lavapipe's 128 MiB maxStorageBufferRange with
/// room to spare, small enough that device memory use does not grow with the frame and that the
/// tests reach the multi-tile path at sizes they can afford.
constexpr std::uint64_t kCostTileBytes = std::uint64_t{64} << 20;

/// Rows first_row..first_row + rows - 1 of a cost volume: bytes offset..offset + bytes - 1 of its
/// `cost`.
struct CostTile {
  int first_row = 0;
  int rows = 0;
  std::size_t offset = 0;
  std::size_t bytes = 0;
};

/// The tiles of whole rows in which the device backends write (prematchCosts) and read
/// (parabolaInputs) a cost volume: as many rows per tile as fit in `tile_bytes`, at least one, so
/// a device buffer of the first (largest) tile's size serves every tile. Throws InputError when
/// one row exceeds `limit_bytes`, the most one device buffer may hold, named by `limit_name`.
inline std::vector<CostTile> costVolumeTiles(const CostVolume& v, std::uint64_t tile_bytes,
                                             std::uint64_t limit_bytes,
                                             const std::string& limit_name) {
  const std::size_t row_bytes = static_cast<std::size_t>(v.width) * v.disparities;
  std::vector<CostTile> tiles;
  if (row_bytes == 0 || v.height <= 0) return tiles;
  if (row_bytes > limit_bytes)
    throw InputError("one row of the cost volume (" + std::to_string(row_bytes) +
                     " bytes) exceeds " + limit_name + " (" + std::to_string(limit_bytes) +
                     " bytes)");
  const int tile_rows = static_cast<int>(std::min<std::uint64_t>(
      v.height, std::max<std::uint64_t>(1, std::min(tile_bytes, limit_bytes) / row_bytes)));
  for (int y0 = 0; y0 < v.height; y0 += tile_rows) {
    const int rows = std::min(tile_rows, v.height - y0);
    tiles.push_back({y0, rows, static_cast<std::size_t>(y0) * row_bytes,
                     static_cast<std::size_t>(rows) * row_bytes});
  }
  return tiles;
}

/// The skeleton both device backends are built on: prematchCosts, fusedPrematchCosts and
/// parabolaInputs check their arguments and split the cost volume into tiles here, once; each
/// backend supplies its tile limits and the transfers and launches over the tiles.
class DeviceBackend : public ComputeBackend {
 public:
  void prematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                     const DescriptorImage& other_local, const DescriptorImage& other_area,
                     int max_disparity, double local_weight, bool rgb_is_left,
                     CostVolume& out) final {
    const DescriptorImage* const inputs[4] = {&ref_local, &ref_area, &other_local, &other_area};
    const std::size_t n = preparePrematchCosts(inputs, max_disparity, out);
    if (n == 0) return;
    const DescriptorImage* const all[6] = {&ref_local,  &ref_area, &other_local,
                                           &other_area, nullptr,   nullptr};
    prematchTiles(all, n, quantizedLocalWeight(local_weight), nullptr, rgb_is_left ? 1 : 0,
                  costTiles(out), out);
  }

  // One kernel pass instead of the default's prematch kernel and host fuse (the 132 MB volume is
  // written once, not written, read and written again).
  void fusedPrematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                          const DescriptorImage& other_local, const DescriptorImage& other_area,
                          const DescriptorImage& ref_second, const DescriptorImage& other_second,
                          int second_bits, double second_weight, int max_disparity,
                          double local_weight, bool rgb_is_left, CostVolume& out) final {
    const DescriptorImage* const inputs[6] = {&ref_local,  &ref_area,   &other_local,
                                              &other_area, &ref_second, &other_second};
    const BinaryCostBlend blend =
        prepareFusedPrematchCosts(inputs, second_bits, second_weight, max_disparity, out);
    const std::size_t n = static_cast<std::size_t>(out.width) * out.height;
    if (n == 0) return;
    prematchTiles(inputs, n, quantizedLocalWeight(local_weight), &blend, rgb_is_left ? 1 : 0,
                  costTiles(out), out);
  }

  void parabolaInputs(const cv::Mat& coarse_disparity, const CostVolume& costs, int radius,
                      cv::Mat& out) final {
    const cv::Mat coarse = prepareParabolaInputs(coarse_disparity, costs, radius, out);
    if (coarse.total() == 0) return;
    parabolaTiles(coarse, costs, radius, costTiles(costs), out);
  }

 protected:
  /// costVolumeTiles of `v` with the device's tile size and buffer limit.
  virtual std::vector<CostTile> costTiles(const CostVolume& v) const = 0;
  /// The pre-matching of `n` pixels (inputs: ref_local, ref_area, other_local, other_area,
  /// ref_second, other_second; weight: quantizedLocalWeight) into `v`, already sized, tile by
  /// tile. blend == nullptr: prematchCosts (the two second images are null); otherwise
  /// fusedPrematchCosts with these blend factors.
  virtual void prematchTiles(const DescriptorImage* const (&inputs)[6], std::size_t n, int weight,
                             const BinaryCostBlend* blend, int rgb_is_left,
                             const std::vector<CostTile>& tiles, CostVolume& v) = 0;
  /// The parabola inputs around `coarse` (continuous, non-empty) into `out`, already sized, reading
  /// `v` tile by tile.
  virtual void parabolaTiles(const cv::Mat& coarse, const CostVolume& v, int radius,
                             const std::vector<CostTile>& tiles, cv::Mat& out) = 0;
};

}  // namespace msstereo::backends
