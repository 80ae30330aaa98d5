// The "opencl" backend: the kernels of cl/*.cl (embedded at build time as kOpenclSource), built
// once per backend. Device buffers are kept between calls and only reallocated when a frame needs
// more than they hold, so a stream of same-sized frames allocates nothing after the first.
#include <CL/opencl.hpp>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <opencv2/core.hpp>

#include "backends/backend_internal.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
extern const char* const kOpenclSource;

namespace backends {
namespace {

std::string typeName(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_GPU) return "gpu";
  if (t & CL_DEVICE_TYPE_CPU) return "cpu";
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

struct ClDevice {
  cl::Platform platform;
  cl::Device device;
};

// Every device of every platform, in platform order (the index --device N refers to).
std::vector<ClDevice> allDevices() {
  std::vector<cl::Platform> platforms;
  try {
    cl::Platform::get(&platforms);
  } catch (const cl::Error& e) {
    // The ICD loader reports "no platform" as an error (CL_PLATFORM_NOT_FOUND_KHR).
    throw InputError(
        "no OpenCL platform found (is an ICD such as pocl-opencl-icd installed? "
        "clGetPlatformIDs returned " +
        std::to_string(e.err()) + ")");
  }
  if (platforms.empty()) throw InputError("no OpenCL platform found (install an OpenCL ICD)");
  std::vector<ClDevice> out;
  for (const cl::Platform& p : platforms) {
    std::vector<cl::Device> devices;
    try {
      p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
      continue;  // a platform without devices (CL_DEVICE_NOT_FOUND)
    }
    for (const cl::Device& d : devices) out.push_back({p, d});
  }
  if (out.empty()) throw InputError("OpenCL platforms found, but no OpenCL device");
  return out;
}

std::size_t roundUp(std::size_t n, std::size_t m) {
  return (n + m - 1) / m * m;
}

// A device buffer that grows on demand and is otherwise reused.
struct Buffer {
  cl::Buffer buffer;
  std::size_t bytes = 0;
  void reserve(const cl::Context& context, cl_mem_flags flags, std::size_t need) {
    need = std::max<std::size_t>(need, 1);
    if (need <= bytes) return;
    buffer = cl::Buffer(context, flags, need);
    bytes = need;
  }
};

// Buffers over host memory (CL_MEM_USE_HOST_PTR) on devices that share memory with the host
// (PoCL, integrated GPUs): kernels read and write the caller's storage directly, which saves a
// copy of every descriptor image and of the 132 MB cost volume per frame. A buffer is kept while
// the caller passes the same storage, as the pipeline does from frame to frame; the descriptor
// image a kernel writes is then the very buffer the pre-matching reads.
class HostBufferCache {
 public:
  // Returned by value (a retained handle): an eviction cannot release a buffer still in use.
  cl::Buffer get(const cl::Context& context, void* host, std::size_t bytes) {
    auto hit = std::find_if(entries_.begin(), entries_.end(),
                            [&](const Entry& e) { return e.ptr == host && e.bytes == bytes; });
    if (hit != entries_.end()) {
      std::rotate(hit, hit + 1, entries_.end());  // most recently used last
      return entries_.back().buffer;
    }
    if (entries_.size() == kCapacity) entries_.erase(entries_.begin());  // least recently used
    entries_.push_back(
        {host, bytes, cl::Buffer(context, CL_MEM_READ_WRITE | CL_MEM_USE_HOST_PTR, bytes, host)});
    return entries_.back().buffer;
  }

 private:
  static constexpr std::size_t kCapacity = 16;  // four descriptor images, cost tiles, spares
  struct Entry {
    const void* ptr;
    std::size_t bytes;
    cl::Buffer buffer;
  };
  std::vector<Entry> entries_;
};

// Mapping is what OpenCL defines as the synchronisation of a host-pointer buffer with its host
// memory; on a host-unified device it returns the host pointer itself and copies nothing.
void syncToHost(cl::CommandQueue& q, const cl::Buffer& b, void* host, std::size_t bytes) {
  void* mapped = q.enqueueMapBuffer(b, CL_TRUE, CL_MAP_READ, 0, bytes);
  if (mapped != host) std::memcpy(host, mapped, bytes);  // a driver that keeps its own copy
  q.enqueueUnmapMemObject(b, mapped);
}
void syncToDevice(cl::CommandQueue& q, const cl::Buffer& b, const void* host, std::size_t bytes) {
  void* mapped = q.enqueueMapBuffer(b, CL_TRUE, CL_MAP_WRITE, 0, bytes);
  if (mapped != host) std::memcpy(mapped, host, bytes);
  q.enqueueUnmapMemObject(b, mapped);
}

// Runtime failures of OpenCL calls become one readable exception (exit code 1: internal error).
[[noreturn]] void rethrow(const cl::Error& e) {
  throw std::runtime_error(std::string("OpenCL: ") + e.what() + " failed with error " +
                           std::to_string(e.err()));
}

class OpenclBackend final : public ComputeBackend {
 public:
  explicit OpenclBackend(const ClDevice& d) : device_(d.device) {
    description_ = "OpenCL: " + device_.getInfo<CL_DEVICE_NAME>() + " (" +
                   d.platform.getInfo<CL_PLATFORM_NAME>() + ", " +
                   device_.getInfo<CL_DEVICE_VERSION>() + ")";
    context_ = cl::Context(device_);
    queue_ = cl::CommandQueue(context_, device_);
    max_alloc_ = device_.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
    // MSSTEREO_OPENCL_ZERO_COPY=0 forces device buffers and copies: a way round a driver whose
    // host-pointer buffers misbehave, and how the tests reach that path on PoCL.
    const char* zero_copy = std::getenv("MSSTEREO_OPENCL_ZERO_COPY");
    host_unified_ = device_.getInfo<CL_DEVICE_HOST_UNIFIED_MEMORY>() == CL_TRUE &&
                    !(zero_copy != nullptr && std::string(zero_copy) == "0");
    program_ = cl::Program(context_, std::string(kOpenclSource));
    try {
      program_.build({device_}, "-cl-std=CL1.2");
    } catch (const cl::Error&) {
      std::string log;
      try {
        log = program_.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device_);
      } catch (const cl::Error&) {
      }
      throw InputError("OpenCL kernels failed to build on " + description_ + ":\n" + log);
    }
    laplace_ = cl::Kernel(program_, "laplace");
    robinson_ = cl::Kernel(program_, "robinson");
    descriptors_ = cl::Kernel(program_, "descriptors");
    prematch_ = cl::Kernel(program_, "prematch");
    parabola_ = cl::Kernel(program_, "parabola_inputs");
    median_ = cl::Kernel(program_, "median");
    // Work-group width: 64 where the device allows it (PoCL vectorises across a work-group),
    // otherwise the largest the kernels accept; never an assumption about a particular device.
    group_ = 64;
    for (cl::Kernel* k : {&laplace_, &robinson_, &descriptors_, &prematch_, &parabola_, &median_})
      group_ =
          std::min<std::size_t>(group_, k->getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device_));
    group_ = std::min<std::size_t>(group_, device_.getInfo<CL_DEVICE_MAX_WORK_ITEM_SIZES>()[0]);
    group_ = std::max<std::size_t>(group_, 1);
  }

  std::string name() const override { return "opencl"; }
  std::string deviceDescription() const override { return description_; }

  void edges(const cv::Mat& gray8, cv::Mat& laplace16, cv::Mat& robinson16) override {
    CV_Assert(gray8.type() == CV_8UC1);
    const cv::Mat src = gray8.isContinuous() ? gray8 : gray8.clone();
    const int w = src.cols, h = src.rows;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    try {
      gray_.reserve(context_, CL_MEM_READ_ONLY, n);
      lap_.reserve(context_, CL_MEM_WRITE_ONLY, 2 * n);
      rob_.reserve(context_, CL_MEM_WRITE_ONLY, 2 * n);
      queue_.enqueueWriteBuffer(gray_.buffer, CL_FALSE, 0, n, src.data);
      for (auto [kernel, dst] : {std::pair{&laplace_, &lap_}, std::pair{&robinson_, &rob_}}) {
        kernel->setArg(0, gray_.buffer);
        kernel->setArg(1, cl_int(w));
        kernel->setArg(2, cl_int(h));
        kernel->setArg(3, dst->buffer);
        queue_.enqueueNDRangeKernel(*kernel, cl::NullRange, cl::NDRange(roundUp(w, group_), h),
                                    cl::NDRange(group_, 1));
      }
      // Fresh matrices, as the reference returns: the caller may still hold the previous ones.
      laplace16 = cv::Mat(h, w, CV_16UC1);
      robinson16 = cv::Mat(h, w, CV_16UC1);
      queue_.enqueueReadBuffer(lap_.buffer, CL_FALSE, 0, 2 * n, laplace16.data);
      queue_.enqueueReadBuffer(rob_.buffer, CL_TRUE, 0, 2 * n, robinson16.data);
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

  void descriptors(const cv::Mat& edges16, const SamplingPattern& pattern,
                   DescriptorImage& out) override {
    CV_Assert(edges16.type() == CV_16UC1);
    out.width = edges16.cols;
    out.height = edges16.rows;
    const std::size_t n = static_cast<std::size_t>(out.width) * out.height;
    out.bits.resize(n);
    if (n == 0) return;
    std::array<cl_char4, 64> pairs;
    int reach = 0;
    for (int i = 0; i < 64; ++i) {
      const SamplePair& s = pattern[i];
      pairs[i] = {{s.ax, s.ay, s.bx, s.by}};
      reach = std::max({reach, std::abs(int(s.ax)), std::abs(int(s.ay)), std::abs(int(s.bx)),
                        std::abs(int(s.by))});
    }
    // Replicated padding on the host, as the reference does: the kernel then indexes directly.
    cv::copyMakeBorder(edges16, padded_, reach, reach, reach, reach + 8, cv::BORDER_REPLICATE);
    const std::size_t padded_bytes = padded_.total() * 2;
    try {
      edges_.reserve(context_, CL_MEM_READ_ONLY, padded_bytes);
      pattern_.reserve(context_, CL_MEM_READ_ONLY, sizeof(pairs));
      if (!host_unified_) desc_.reserve(context_, CL_MEM_WRITE_ONLY, 8 * n);
      const cl::Buffer dst =
          host_unified_ ? wrapped_.get(context_, out.bits.data(), 8 * n) : desc_.buffer;
      queue_.enqueueWriteBuffer(edges_.buffer, CL_FALSE, 0, padded_bytes, padded_.data);
      queue_.enqueueWriteBuffer(pattern_.buffer, CL_FALSE, 0, sizeof(pairs), pairs.data());
      descriptors_.setArg(0, edges_.buffer);
      descriptors_.setArg(1, cl_int(out.width));
      descriptors_.setArg(2, cl_int(out.height));
      descriptors_.setArg(3, cl_int(reach));
      descriptors_.setArg(4, pattern_.buffer);
      descriptors_.setArg(5, dst);
      queue_.enqueueNDRangeKernel(descriptors_, cl::NullRange,
                                  cl::NDRange(roundUp((out.width + 7) / 8, group_), out.height),
                                  cl::NDRange(group_, 1));
      if (host_unified_)
        syncToHost(queue_, dst, out.bits.data(), 8 * n);
      else
        queue_.enqueueReadBuffer(desc_.buffer, CL_TRUE, 0, 8 * n, out.bits.data());
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

  void prematch(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                const DescriptorImage& other_local, const DescriptorImage& other_area,
                int max_disparity, double local_weight, bool rgb_is_left, CostVolume& v) override {
    CV_Assert(max_disparity >= 0);
    const std::size_t n = shapeCostVolume(v, ref_local.width, ref_local.height, max_disparity);
    const std::size_t row_bytes = static_cast<std::size_t>(v.width) * v.disparities;
    if (n == 0) return;
    // Tiles of rows (tileRows); on host-unified devices windows onto the caller's volume.
    const int tile_rows = tileRows(v.height, row_bytes);
    try {
      const DescriptorImage* inputs[4] = {&ref_local, &ref_area, &other_local, &other_area};
      cl::Buffer wrapped_inputs[4];  // held until the kernels have run
      for (int i = 0; i < 4; ++i) {
        CV_Assert(inputs[i]->width == v.width && inputs[i]->height == v.height);
        if (host_unified_) {
          // The host may have written the image since (the tests do): synchronise, no copy.
          void* bits = const_cast<std::uint64_t*>(inputs[i]->bits.data());
          wrapped_inputs[i] = wrapped_.get(context_, bits, 8 * n);
          syncToDevice(queue_, wrapped_inputs[i], bits, 8 * n);
          prematch_.setArg(i, wrapped_inputs[i]);
        } else {
          in_[i].reserve(context_, CL_MEM_READ_ONLY, 8 * n);
          queue_.enqueueWriteBuffer(in_[i].buffer, CL_FALSE, 0, 8 * n, inputs[i]->bits.data());
          prematch_.setArg(i, in_[i].buffer);
        }
      }
      prematch_.setArg(4, cl_int(v.width));
      prematch_.setArg(5, cl_int(v.disparities));
      prematch_.setArg(6, cl_int(quantizedLocalWeight(local_weight)));
      prematch_.setArg(7, cl_int(rgb_is_left ? 1 : 0));
      if (!host_unified_) cost_.reserve(context_, CL_MEM_READ_WRITE, tile_rows * row_bytes);
      for (int y0 = 0; y0 < v.height; y0 += tile_rows) {
        const int rows = std::min(tile_rows, v.height - y0);
        std::uint8_t* dst = v.cost.data() + static_cast<std::size_t>(y0) * row_bytes;
        const std::size_t bytes = rows * row_bytes;
        prematch_.setArg(8, cl_int(y0));
        const cl::Buffer tile = host_unified_ ? wrapped_.get(context_, dst, bytes) : cost_.buffer;
        prematch_.setArg(9, tile);
        queue_.enqueueNDRangeKernel(prematch_, cl::NullRange,
                                    cl::NDRange(roundUp(v.width, group_), rows),
                                    cl::NDRange(group_, 1));
        if (host_unified_) {
          syncToHost(queue_, tile, dst, bytes);
        } else {
          queue_.enqueueReadBuffer(cost_.buffer, CL_TRUE, 0, bytes, dst);
        }
      }
      queue_.finish();
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

  void median(const cv::Mat& image8, int ksize, cv::Mat& out) override {
    const cv::Mat src = prepareMedian(image8, ksize, out);
    if (src.empty()) return;
    const std::size_t n = src.total() * src.channels();
    try {
      median_in_.reserve(context_, CL_MEM_READ_ONLY, n);
      median_out_.reserve(context_, CL_MEM_WRITE_ONLY, n);
      queue_.enqueueWriteBuffer(median_in_.buffer, CL_FALSE, 0, n, src.data);
      median_.setArg(0, median_in_.buffer);
      median_.setArg(1, cl_int(src.cols));
      median_.setArg(2, cl_int(src.rows));
      median_.setArg(3, cl_int(src.channels()));
      median_.setArg(4, cl_int(ksize));
      median_.setArg(5, median_out_.buffer);
      queue_.enqueueNDRangeKernel(median_, cl::NullRange,
                                  cl::NDRange(roundUp(src.cols * src.channels(), group_), src.rows),
                                  cl::NDRange(group_, 1));
      queue_.enqueueReadBuffer(median_out_.buffer, CL_TRUE, 0, n, out.data);
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

  void parabolaInputs(const CostVolume& v, const cv::Mat& coarse_disparity, int radius,
                      cv::Mat& out) override {
    const cv::Mat src = prepareParabolaInputs(v, coarse_disparity, radius, out);
    const std::size_t n = src.total();
    if (n == 0) return;
    const std::size_t row_bytes = static_cast<std::size_t>(v.width) * v.disparities;
    const int tile_rows = tileRows(v.height, row_bytes);
    try {
      cl::Buffer coarse_buffer, out_buffer;
      if (host_unified_) {
        coarse_buffer = wrapped_.get(context_, src.data, 4 * n);
        syncToDevice(queue_, coarse_buffer, src.data, 4 * n);
        out_buffer = wrapped_.get(context_, out.data, 8 * n);
      } else {
        coarse_.reserve(context_, CL_MEM_READ_ONLY, 4 * n);
        parabola_out_.reserve(context_, CL_MEM_WRITE_ONLY, 8 * n);
        cost_.reserve(context_, CL_MEM_READ_WRITE, tile_rows * row_bytes);
        queue_.enqueueWriteBuffer(coarse_.buffer, CL_FALSE, 0, 4 * n, src.data);
        coarse_buffer = coarse_.buffer;
        out_buffer = parabola_out_.buffer;
      }
      parabola_.setArg(1, coarse_buffer);
      parabola_.setArg(2, cl_int(v.width));
      parabola_.setArg(3, cl_int(v.disparities));
      parabola_.setArg(4, cl_int(radius));
      parabola_.setArg(7, out_buffer);
      for (int y0 = 0; y0 < v.height; y0 += tile_rows) {
        const int rows = std::min(tile_rows, v.height - y0);
        auto* tile_data =
            const_cast<std::uint8_t*>(v.cost.data()) + static_cast<std::size_t>(y0) * row_bytes;
        const std::size_t bytes = rows * row_bytes;
        cl::Buffer tile = cost_.buffer;
        if (host_unified_) {
          tile = wrapped_.get(context_, tile_data, bytes);
          syncToDevice(queue_, tile, tile_data, bytes);
        } else {
          queue_.enqueueWriteBuffer(cost_.buffer, CL_FALSE, 0, bytes, tile_data);
        }
        parabola_.setArg(0, tile);
        parabola_.setArg(5, cl_int(y0));
        parabola_.setArg(6, cl_int(rows));
        queue_.enqueueNDRangeKernel(parabola_, cl::NullRange,
                                    cl::NDRange(roundUp(v.width, group_), rows),
                                    cl::NDRange(group_, 1));
      }
      if (host_unified_)
        syncToHost(queue_, out_buffer, out.data, 8 * n);
      else
        queue_.enqueueReadBuffer(parabola_out_.buffer, CL_TRUE, 0, 8 * n, out.data);
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

 private:
  // Rows per tile of a cost volume: all of it where the device can allocate it (host memory on
  // host-unified devices), otherwise tiles of at most 64 MiB, so device memory stays bounded
  // whatever the frame and the tests reach the multi-tile path at sizes they can afford.
  int tileRows(int height, std::size_t row_bytes) const {
    const std::uint64_t limit =
        host_unified_ ? max_alloc_ : std::min<std::uint64_t>(max_alloc_, std::uint64_t{64} << 20);
    return static_cast<int>(
        std::min<std::uint64_t>(height, std::max<std::uint64_t>(1, limit / row_bytes)));
  }

  cl::Device device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  cl::Program program_;
  cl::Kernel laplace_, robinson_, descriptors_, prematch_, parabola_, median_;
  std::string description_;
  std::uint64_t max_alloc_ = 0;
  bool host_unified_ = false;  ///< device memory is host memory: wrap instead of copying
  std::size_t group_ = 1;
  cv::Mat padded_;  // host-side padded edge image, reused
  Buffer gray_, lap_, rob_, edges_, pattern_, desc_, in_[4], cost_, coarse_, parabola_out_,
      median_in_, median_out_;
  HostBufferCache wrapped_;  // host-unified devices: descriptor images and cost tiles
};

}  // namespace

std::unique_ptr<ComputeBackend> makeOpenclBackend(const std::string& selector, bool gpu_only) {
  try {
    std::vector<ClDevice> candidates;
    for (const ClDevice& d : allDevices())
      if (!gpu_only || (d.device.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_GPU))
        candidates.push_back(d);
    if (candidates.empty()) throw InputError("no OpenCL GPU device found");
    std::vector<std::string> names;
    for (const ClDevice& d : candidates) names.push_back(d.device.getInfo<CL_DEVICE_NAME>());
    return std::make_unique<OpenclBackend>(candidates[selectDevice("OpenCL", names, selector)]);
  } catch (const cl::Error& e) {
    throw InputError(std::string("OpenCL set-up failed: ") + e.what() + " returned " +
                     std::to_string(e.err()));
  }
}

void listOpenclDevices(std::vector<DeviceInfo>& out, std::vector<std::string>* problems) {
  try {
    int index = 0;
    for (const ClDevice& d : allDevices()) {
      DeviceInfo info;
      info.api = "opencl";
      info.index = index++;
      info.name = d.device.getInfo<CL_DEVICE_NAME>();
      info.type = typeName(d.device.getInfo<CL_DEVICE_TYPE>());
      info.driver =
          d.platform.getInfo<CL_PLATFORM_NAME>() + " " + d.device.getInfo<CL_DRIVER_VERSION>();
      info.max_work_group_size = d.device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
      info.global_memory = d.device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      info.local_memory = d.device.getInfo<CL_DEVICE_LOCAL_MEM_SIZE>();
      info.max_allocation = d.device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
      out.push_back(info);
    }
  } catch (const std::exception& e) {
    if (problems) problems->push_back(std::string("OpenCL: ") + e.what());
  }
}

}  // namespace backends
}  // namespace msstereo
