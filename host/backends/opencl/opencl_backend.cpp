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
  static constexpr std::size_t kCapacity = 16;  // six descriptor images, cost tiles, spares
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

// The kernel table: one row per kernel of cl/*.cl, in KernelId order, with the number of
// arguments it takes (checked against the built program, and by launch against each call). It
// drives the kernels' creation and the work-group width; the cl::Kernel handles release them.
struct KernelSpec {
  KernelId id;
  const char* name;
  cl_uint args;
};
constexpr KernelSpec kKernels[] = {
    {KernelId::kLaplace, "laplace", 4},
    {KernelId::kRobinson, "robinson", 4},
    {KernelId::kDescriptors, "descriptors", 6},
    {KernelId::kPrematch, "prematch", 10},
    {KernelId::kParabolaInputs, "parabola_inputs", 8},
    {KernelId::kMedian, "median", 6},
    {KernelId::kFusedPrematch, "fused_prematch", 14},
};
static_assert(inKernelOrder(kKernels), "kKernels lists the kernels in KernelId order");

class OpenclBackend final : public DeviceBackend {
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
    // Work-group width: 64 where the device allows it (PoCL vectorises across a work-group),
    // otherwise the largest every kernel accepts; never an assumption about a particular device.
    group_ = 64;
    for (const KernelSpec& spec : kKernels) {
      cl::Kernel& k = kernels_[kernelIndex(spec.id)];
      k = cl::Kernel(program_, spec.name);
      const cl_uint args = k.getInfo<CL_KERNEL_NUM_ARGS>();
      if (args != spec.args)
        throw std::logic_error(std::string("OpenCL kernel ") + spec.name + " takes " +
                               std::to_string(args) + " arguments, the kernel table says " +
                               std::to_string(spec.args));
      group_ =
          std::min<std::size_t>(group_, k.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device_));
    }
    group_ = std::min<std::size_t>(group_, device_.getInfo<CL_DEVICE_MAX_WORK_ITEM_SIZES>()[0]);
    group_ = std::max<std::size_t>(group_, 1);
  }

  std::string name() const override { return "opencl"; }
  std::string deviceDescription() const override { return description_; }

  void medianFilter(const cv::Mat& image8, int ksize, cv::Mat& out) override {
    const cv::Mat src = prepareMedian(image8, ksize, out);
    if (src.empty()) return;
    const std::size_t n = src.total() * src.channels();
    try {
      median_in_.reserve(context_, CL_MEM_READ_ONLY, n);
      median_out_.reserve(context_, CL_MEM_WRITE_ONLY, n);
      queue_.enqueueWriteBuffer(median_in_.buffer, CL_FALSE, 0, n, src.data);
      launch<KernelId::kMedian>(src.cols * src.channels(), src.rows, median_in_.buffer,
                                cl_int(src.cols), cl_int(src.rows), cl_int(src.channels()),
                                cl_int(ksize), median_out_.buffer);
      queue_.enqueueReadBuffer(median_out_.buffer, CL_TRUE, 0, n, out.data);
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

  void laplaceEdges(const cv::Mat& gray8, cv::Mat& out) override {
    edgeImage<KernelId::kLaplace>(gray8, out);
  }
  void robinsonEdges(const cv::Mat& gray8, cv::Mat& out) override {
    edgeImage<KernelId::kRobinson>(gray8, out);
  }

  void computeDescriptors(const cv::Mat& edges16, const SamplingPattern& pattern,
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
      queue_.enqueueWriteBuffer(edges_.buffer, CL_FALSE, 0, padded_bytes, padded_.data);
      queue_.enqueueWriteBuffer(pattern_.buffer, CL_FALSE, 0, sizeof(pairs), pairs.data());
      const cl::Buffer dst = outputBuffer(desc_, CL_MEM_WRITE_ONLY, out.bits.data(), 8 * n);
      launch<KernelId::kDescriptors>((out.width + 7) / 8, out.height, edges_.buffer,
                                     cl_int(out.width), cl_int(out.height), cl_int(reach),
                                     pattern_.buffer, dst);
      output(dst, out.bits.data(), 8 * n);
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

 protected:
  void prematchTiles(const DescriptorImage* const (&inputs)[6], std::size_t n, int weight,
                     const BinaryCostBlend* blend, int rgb_is_left,
                     const std::vector<CostTile>& tiles, CostVolume& v) override {
    try {
      cl::Buffer in[6];  // held until the kernels have run
      for (int i = 0; i < (blend ? 6 : 4); ++i)
        in[i] = input(in_[i], CL_MEM_READ_ONLY, inputs[i]->bits.data(), 8 * n);
      for (const CostTile& t : tiles) {
        std::uint8_t* dst = v.cost.data() + t.offset;
        // The first tile is the largest: the device buffer is sized once.
        const cl::Buffer tile = outputBuffer(cost_, CL_MEM_READ_WRITE, dst, t.bytes);
        if (blend)
          launch<KernelId::kFusedPrematch>(v.width, t.rows, in[0], in[1], in[2], in[3], in[4],
                                           in[5], cl_uint(blend->descriptor_factor),
                                           cl_uint(blend->second_factor), cl_int(v.width),
                                           cl_int(v.disparities), cl_int(weight),
                                           cl_int(rgb_is_left), cl_int(t.first_row), tile);
        else
          launch<KernelId::kPrematch>(v.width, t.rows, in[0], in[1], in[2], in[3], cl_int(v.width),
                                      cl_int(v.disparities), cl_int(weight), cl_int(rgb_is_left),
                                      cl_int(t.first_row), tile);
        output(tile, dst, t.bytes);
      }
      queue_.finish();
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

  void parabolaTiles(const cv::Mat& src, const CostVolume& v, int radius,
                     const std::vector<CostTile>& tiles, cv::Mat& out) override {
    const std::size_t n = src.total();
    try {
      const cl::Buffer coarse = input(coarse_, CL_MEM_READ_ONLY, src.data, 4 * n);
      const cl::Buffer dst = outputBuffer(parabola_out_, CL_MEM_WRITE_ONLY, out.data, 8 * n);
      for (const CostTile& t : tiles) {
        const cl::Buffer tile = input(cost_, CL_MEM_READ_WRITE, v.cost.data() + t.offset, t.bytes);
        launch<KernelId::kParabolaInputs>(v.width, t.rows, tile, coarse, cl_int(v.width),
                                          cl_int(v.disparities), cl_int(radius),
                                          cl_int(t.first_row), cl_int(t.rows), dst);
      }
      output(dst, out.data, 8 * n);
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

 private:
  // Sets kernel `id`'s arguments in order, as many as its table row says, and enqueues it over
  // `columns` x `rows` work items in work groups of group_ x 1.
  template <KernelId id, class... Args>
  void launch(std::size_t columns, std::size_t rows, const Args&... args) {
    static_assert(sizeof...(Args) == kKernels[kernelIndex(id)].args,
                  "the arguments of a kernel launch match its kernel table row");
    cl::Kernel& k = kernels_[kernelIndex(id)];
    cl_uint i = 0;
    (k.setArg(i++, args), ...);
    queue_.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(roundUp(columns, group_), rows),
                                cl::NDRange(group_, 1));
  }

  // laplaceEdges and robinsonEdges: one kernel each, the same arguments.
  template <KernelId id>
  void edgeImage(const cv::Mat& gray8, cv::Mat& out) {
    CV_Assert(gray8.type() == CV_8UC1);
    const cv::Mat src = gray8.isContinuous() ? gray8 : gray8.clone();
    const int w = src.cols, h = src.rows;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    try {
      gray_.reserve(context_, CL_MEM_READ_ONLY, n);
      edge_.reserve(context_, CL_MEM_WRITE_ONLY, 2 * n);
      queue_.enqueueWriteBuffer(gray_.buffer, CL_FALSE, 0, n, src.data);
      launch<id>((w + 7) / 8, h, gray_.buffer, cl_int(w), cl_int(h), edge_.buffer);  // runs of 8
      out =
          cv::Mat(h, w, CV_16UC1);  // fresh, as the reference returns: the caller may hold the old
      queue_.enqueueReadBuffer(edge_.buffer, CL_TRUE, 0, 2 * n, out.data);
    } catch (const cl::Error& e) {
      rethrow(e);
    }
  }

  // The buffer a kernel reads `bytes` of the caller's `host` memory from: on host-unified devices
  // that memory itself, synchronised (the host may have written it since: the tests do), no copy;
  // otherwise `staging`, filled by a copy.
  cl::Buffer input(Buffer& staging, cl_mem_flags flags, const void* host, std::size_t bytes) {
    if (host_unified_) {
      void* p = const_cast<void*>(host);
      cl::Buffer b = wrapped_.get(context_, p, bytes);
      syncToDevice(queue_, b, p, bytes);
      return b;
    }
    staging.reserve(context_, flags, bytes);
    queue_.enqueueWriteBuffer(staging.buffer, CL_FALSE, 0, bytes, host);
    return staging.buffer;
  }
  // The buffer a kernel writes `bytes` of the caller's `host` memory into: that memory itself on
  // host-unified devices, otherwise `staging`; output() then brings the result to `host`.
  cl::Buffer outputBuffer(Buffer& staging, cl_mem_flags flags, void* host, std::size_t bytes) {
    if (host_unified_) return wrapped_.get(context_, host, bytes);
    staging.reserve(context_, flags, bytes);
    return staging.buffer;
  }
  // Waits for the kernel that wrote `b` (an outputBuffer) and makes its result visible in `host`.
  void output(const cl::Buffer& b, void* host, std::size_t bytes) {
    if (host_unified_)
      syncToHost(queue_, b, host, bytes);
    else
      queue_.enqueueReadBuffer(b, CL_TRUE, 0, bytes, host);
  }

  // The tiles of a cost volume: on host-unified devices all of it where the device can allocate
  // it (host memory), otherwise tiles of at most kCostTileBytes, so device memory stays bounded
  // whatever the frame.
  std::vector<CostTile> costTiles(const CostVolume& v) const override {
    return costVolumeTiles(v, host_unified_ ? max_alloc_ : kCostTileBytes, max_alloc_,
                           "the OpenCL device's CL_DEVICE_MAX_MEM_ALLOC_SIZE");
  }

  cl::Device device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  cl::Program program_;
  std::array<cl::Kernel, kKernelCount> kernels_;  // indexed by KernelId, made from kKernels
  std::string description_;
  std::uint64_t max_alloc_ = 0;
  bool host_unified_ = false;  ///< device memory is host memory: wrap instead of copying
  std::size_t group_ = 1;
  cv::Mat padded_;  // host-side padded edge image, reused
  Buffer gray_, edge_, edges_, pattern_, desc_, in_[6], cost_, coarse_, parabola_out_, median_in_,
      median_out_;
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
