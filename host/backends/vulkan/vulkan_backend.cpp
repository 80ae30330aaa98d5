// The "vulkan" backend: the compute shaders of shaders/*.comp, compiled to SPIR-V and validated
// by spirv-val at build time and embedded here. Pipelines are created once per backend; buffers
// are host-visible (lavapipe and Jetson-class GPUs share memory with the CPU), mapped once, and
// reused while a frame fits in them.
//
// Set MSSTEREO_VULKAN_VALIDATION=1 to load VK_LAYER_KHRONOS_validation with a debug messenger:
// every validation error then makes the current call throw (the parity tests run this way).
#include <vulkan/vulkan.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "backends/backend_internal.hpp"
#include "msstereo/types.hpp"
#include "shaders/descriptors_spv.h"
#include "shaders/fused_prematch_spv.h"
#include "shaders/laplace_spv.h"
#include "shaders/median_spv.h"
#include "shaders/parabola_inputs_spv.h"
#include "shaders/prematch_spv.h"
#include "shaders/robinson_spv.h"

namespace msstereo::backends {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

// A zero-initialised Vulkan info structure with its type tag.
template <class T>
T vkStruct(VkStructureType type) {
  T v{};
  v.sType = type;
  return v;
}

void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS)
    throw std::runtime_error(std::string("Vulkan: ") + what + " failed with VkResult " +
                             std::to_string(static_cast<int>(r)));
}

bool validationRequested() {
  const char* v = std::getenv("MSSTEREO_VULKAN_VALIDATION");
  return v && *v && std::string(v) != "0";
}

std::string typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "gpu";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated-gpu";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "cpu";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual-gpu";
    default:
      return "other";
  }
}

std::string versionText(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

// The instance, with the validation layer and its messenger when requested. Validation errors
// are collected in `errors` and turned into exceptions by the backend after each call.
struct Instance {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  std::vector<std::string> errors;

  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                  VkDebugUtilsMessageTypeFlagsEXT,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                  void* user) {
    if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)
      static_cast<Instance*>(user)->errors.push_back(data->pMessage ? data->pMessage : "?");
    else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT)
      std::cerr << "vulkan validation warning: " << (data->pMessage ? data->pMessage : "") << "\n";
    return VK_FALSE;
  }

  Instance() {
    const bool validate = validationRequested();
    std::vector<const char*> layers, extensions;
    if (validate) {
      std::uint32_t count = 0;
      vkEnumerateInstanceLayerProperties(&count, nullptr);
      std::vector<VkLayerProperties> available(count);
      vkEnumerateInstanceLayerProperties(&count, available.data());
      const bool found = std::any_of(available.begin(), available.end(), [](const auto& l) {
        return std::strcmp(l.layerName, kValidationLayer) == 0;
      });
      if (!found)
        throw InputError(std::string("MSSTEREO_VULKAN_VALIDATION is set but the layer ") +
                         kValidationLayer + " is not installed (vulkan-validationlayers)");
      layers.push_back(kValidationLayer);
      extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    auto app = vkStruct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
    app.pApplicationName = "msstereo";
    app.apiVersion = VK_API_VERSION_1_1;
    auto info = vkStruct<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
    info.pApplicationInfo = &app;
    info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    const VkResult r = vkCreateInstance(&info, nullptr, &instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
      throw InputError("no Vulkan driver found (vkCreateInstance returned " +
                       std::to_string(static_cast<int>(r)) +
                       "; on Debian install mesa-vulkan-drivers, or check VK_ICD_FILENAMES)");
    check(r, "vkCreateInstance");
    if (validate) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
      auto m = vkStruct<VkDebugUtilsMessengerCreateInfoEXT>(
          VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
      m.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                          VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
      m.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                      VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                      VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
      m.pfnUserCallback = &Instance::onMessage;
      m.pUserData = this;
      if (!create || create(instance, &m, nullptr, &messenger) != VK_SUCCESS) {
        vkDestroyInstance(instance, nullptr);
        throw std::runtime_error("Vulkan: could not create the validation debug messenger");
      }
    }
  }
  ~Instance() {
    if (messenger) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy) destroy(instance, messenger, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
  }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  std::vector<VkPhysicalDevice> devices() const {
    std::uint32_t count = 0;
    check(vkEnumeratePhysicalDevices(instance, &count, nullptr), "vkEnumeratePhysicalDevices");
    std::vector<VkPhysicalDevice> out(count);
    check(vkEnumeratePhysicalDevices(instance, &count, out.data()), "vkEnumeratePhysicalDevices");
    return out;
  }
};

// The push-constant block of shaders/common.glsl.
struct Params {
  std::int32_t width = 0, height = 0, disparities = 0, weight = 0, rgb_is_left = 0, first_row = 0;
  std::uint32_t count = 0, bytes = 0;
  std::int32_t radius = 0;
  std::int32_t channels = 0, ksize = 0;
  std::uint32_t descriptor_factor = 0, second_factor = 0;
};

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  VkDeviceSize bytes = 0;
};

// The kernel table: one row per shader of shaders/*.comp, in KernelId order, with its SPIR-V, the
// storage buffers it binds (bindings 0..bindings - 1) and the size of its push-constant block. It
// drives the pipelines' creation, the descriptor pool's size and the teardown.
struct KernelSpec {
  KernelId id;
  const char* name;
  const std::uint32_t* spirv;
  std::size_t spirv_bytes;
  std::uint32_t bindings;
  std::uint32_t push_bytes;
};
constexpr KernelSpec kKernels[] = {
    {KernelId::kLaplace, "laplace", kSpirv_laplace, sizeof(kSpirv_laplace), 2, sizeof(Params)},
    {KernelId::kRobinson, "robinson", kSpirv_robinson, sizeof(kSpirv_robinson), 2, sizeof(Params)},
    {KernelId::kDescriptors, "descriptors", kSpirv_descriptors, sizeof(kSpirv_descriptors), 3,
     sizeof(Params)},
    {KernelId::kPrematch, "prematch", kSpirv_prematch, sizeof(kSpirv_prematch), 5, sizeof(Params)},
    {KernelId::kParabolaInputs, "parabola_inputs", kSpirv_parabola_inputs,
     sizeof(kSpirv_parabola_inputs), 3, sizeof(Params)},
    {KernelId::kMedian, "median", kSpirv_median, sizeof(kSpirv_median), 2, sizeof(Params)},
    {KernelId::kFusedPrematch, "fused_prematch", kSpirv_fused_prematch,
     sizeof(kSpirv_fused_prematch), 7, sizeof(Params)},
};
static_assert(inKernelOrder(kKernels), "kKernels lists the kernels in KernelId order");

// The Vulkan objects of one kernel, made from its kKernels row.
struct Kernel {
  VkShaderModule module = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
};

VkDeviceSize roundUp4(VkDeviceSize n) {
  return (n + 3) / 4 * 4;
}

class VulkanBackend final : public DeviceBackend {
 public:
  VulkanBackend(std::unique_ptr<Instance> instance, VkPhysicalDevice physical)
      : instance_(std::move(instance)), physical_(physical) {
    try {
      setUp();
    } catch (...) {
      tearDown();
      throw;
    }
  }
  ~VulkanBackend() override { tearDown(); }

  std::string name() const override { return "vulkan"; }
  std::string deviceDescription() const override { return description_; }

  void medianFilter(const cv::Mat& image8, int ksize, cv::Mat& out) override {
    const cv::Mat src = prepareMedian(image8, ksize, out);
    if (src.empty()) return;
    const std::size_t n = src.total() * src.channels();
    fitsOneBuffer(n, "image");
    reserve(median_in_, roundUp4(n));
    reserve(median_out_, roundUp4(n));
    std::memcpy(median_in_.mapped, src.data, n);
    Params p;
    p.width = src.cols;
    p.height = src.rows;
    p.channels = src.channels();
    p.ksize = ksize;
    p.bytes = static_cast<std::uint32_t>(n);
    p.count = static_cast<std::uint32_t>((n + 3) / 4);  // four bytes per invocation
    run(KernelId::kMedian, {&median_in_, &median_out_}, p, p.count);
    std::memcpy(out.data, median_out_.mapped, n);
  }

  void laplaceEdges(const cv::Mat& gray8, cv::Mat& out) override {
    edgeImage(KernelId::kLaplace, gray8, out);
  }
  void robinsonEdges(const cv::Mat& gray8, cv::Mat& out) override {
    edgeImage(KernelId::kRobinson, gray8, out);
  }

  void computeDescriptors(const cv::Mat& edges16, const SamplingPattern& pattern,
                          DescriptorImage& out) override {
    CV_Assert(edges16.type() == CV_16UC1);
    const cv::Mat src = edges16.isContinuous() ? edges16 : edges16.clone();
    const std::size_t n = src.total();
    fitsOneBuffer(8 * n, "descriptor image");
    reserve(edges_, roundUp4(2 * n));
    reserve(pattern_, 64 * 4 * sizeof(std::int32_t));
    reserve(desc_, 8 * n);
    std::memcpy(edges_.mapped, src.data, 2 * n);
    auto* pairs = static_cast<std::int32_t*>(pattern_.mapped);
    for (int i = 0; i < 64; ++i) {
      pairs[4 * i + 0] = pattern[i].ax;
      pairs[4 * i + 1] = pattern[i].ay;
      pairs[4 * i + 2] = pattern[i].bx;
      pairs[4 * i + 3] = pattern[i].by;
    }
    Params p;
    p.width = src.cols;
    p.height = src.rows;
    p.count = static_cast<std::uint32_t>(n);
    run(KernelId::kDescriptors, {&edges_, &pattern_, &desc_}, p, p.count);
    out.width = src.cols;
    out.height = src.rows;
    out.bits.resize(n);
    // uvec2 (low word first) is the memory layout of a little-endian uint64.
    std::memcpy(out.bits.data(), desc_.mapped, 8 * n);
  }

 protected:
  void prematchTiles(const DescriptorImage* const (&inputs)[6], std::size_t n, int weight,
                     const BinaryCostBlend* blend, int rgb_is_left,
                     const std::vector<CostTile>& tiles, CostVolume& v) override {
    fitsOneBuffer(8 * n, "descriptor image");
    const int images = blend ? 6 : 4;
    for (int i = 0; i < images; ++i) {
      reserve(in_[i], 8 * n);
      std::memcpy(in_[i].mapped, inputs[i]->bits.data(), 8 * n);
    }
    reserve(cost_, (tiles.front().bytes + 15) / 16 * 16);  // the first tile is the largest
    Params p;
    p.width = v.width;
    p.height = v.height;
    p.disparities = v.disparities;
    p.weight = weight;
    p.rgb_is_left = rgb_is_left;
    if (blend) {
      p.descriptor_factor = blend->descriptor_factor;
      p.second_factor = blend->second_factor;
    }
    for (const CostTile& t : tiles) {
      p.first_row = t.first_row;
      p.bytes = static_cast<std::uint32_t>(t.bytes);
      p.count = static_cast<std::uint32_t>((t.bytes + 15) / 16);  // 16 cost bytes per invocation
      if (blend)
        run(KernelId::kFusedPrematch,
            {&in_[0], &in_[1], &in_[2], &in_[3], &in_[4], &in_[5], &cost_}, p, p.count);
      else
        run(KernelId::kPrematch, {&in_[0], &in_[1], &in_[2], &in_[3], &cost_}, p, p.count);
      std::memcpy(v.cost.data() + t.offset, cost_.mapped, t.bytes);
    }
  }

  void parabolaTiles(const cv::Mat& src, const CostVolume& v, int radius,
                     const std::vector<CostTile>& tiles, cv::Mat& out) override {
    const std::size_t n = src.total();
    fitsOneBuffer(8 * n, "parabola input image");
    reserve(coarse_, 4 * n);
    reserve(parabola_out_, 8 * n);
    reserve(cost_, (tiles.front().bytes + 15) / 16 * 16);  // the first tile is the largest
    std::memcpy(coarse_.mapped, src.data, 4 * n);
    Params p;
    p.width = v.width;
    p.height = v.height;
    p.disparities = v.disparities;
    p.radius = radius;
    for (const CostTile& t : tiles) {
      std::memcpy(cost_.mapped, v.cost.data() + t.offset, t.bytes);
      p.first_row = t.first_row;
      p.count = static_cast<std::uint32_t>(t.rows) * static_cast<std::uint32_t>(v.width);
      run(KernelId::kParabolaInputs, {&cost_, &coarse_, &parabola_out_}, p, p.count);
    }
    std::memcpy(out.data, parabola_out_.mapped, 8 * n);  // uvec2 per pixel = CV_16SC4's bytes
  }

 private:
  // laplaceEdges and robinsonEdges: one shader each, the same buffers.
  void edgeImage(KernelId id, const cv::Mat& gray8, cv::Mat& out) {
    CV_Assert(gray8.type() == CV_8UC1);
    const cv::Mat src = gray8.isContinuous() ? gray8 : gray8.clone();
    const std::size_t n = src.total();
    fitsOneBuffer(2 * n, "edge image");
    reserve(gray_, roundUp4(n));
    reserve(edge_, roundUp4(2 * n));
    std::memcpy(gray_.mapped, src.data, n);
    Params p;
    p.width = src.cols;
    p.height = src.rows;
    p.count = static_cast<std::uint32_t>((n + 1) / 2);  // two pixels per invocation
    run(id, {&gray_, &edge_}, p, p.count);
    out = cv::Mat(src.rows, src.cols, CV_16UC1);  // fresh, as the reference returns
    std::memcpy(out.data, edge_.mapped, 2 * n);
  }

  // The tiles of a cost volume, shared by the pre-matching and the parabola inputs: at most
  // kCostTileBytes and the device's storage-buffer range, minus one group of 16 bytes because the
  // pre-matching shader writes whole groups (padding after the tile).
  std::vector<CostTile> costTiles(const CostVolume& v) const override {
    const VkDeviceSize limit = std::min<VkDeviceSize>(kCostTileBytes, max_range_) - 16;
    return costVolumeTiles(v, limit, limit, "the Vulkan device's storage buffer range");
  }

  void setUp() {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(physical_, &props);
    limits_ = props.limits;
    max_range_ = limits_.maxStorageBufferRange;
    description_ = std::string("Vulkan: ") + props.deviceName + " (" + typeName(props.deviceType) +
                   ", API " + versionText(props.apiVersion) + ")";

    std::uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &count, families.data());
    family_ = UINT32_MAX;
    for (std::uint32_t i = 0; i < count; ++i)
      if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
        family_ = i;
        break;
      }
    if (family_ == UINT32_MAX) throw InputError(description_ + " has no compute queue");

    const float priority = 1.0f;
    auto queue_info = vkStruct<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
    queue_info.queueFamilyIndex = family_;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    // No optional features: the shaders use 32-bit integers only (no shaderInt64, no 8/16-bit
    // storage), which every Vulkan 1.0 device supports.
    auto device_info = vkStruct<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    check(vkCreateDevice(physical_, &device_info, nullptr, &device_), "vkCreateDevice");
    vkGetDeviceQueue(device_, family_, 0, &queue_);

    VkPhysicalDeviceMemoryProperties memory;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory);
    // Host-visible and coherent memory, cached where offered (read-back of the cost volume).
    const VkMemoryPropertyFlags need =
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    memory_type_ = UINT32_MAX;
    for (int pass = 0; pass < 2 && memory_type_ == UINT32_MAX; ++pass)
      for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
        const VkMemoryPropertyFlags f = memory.memoryTypes[i].propertyFlags;
        const bool cached = (f & VK_MEMORY_PROPERTY_HOST_CACHED_BIT) != 0;
        if ((f & need) == need && (pass == 1 || cached)) {
          memory_type_ = i;
          break;
        }
      }
    if (memory_type_ == UINT32_MAX)
      throw InputError(description_ + " has no host-visible coherent memory");

    auto pool_info = vkStruct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
    pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool_info.queueFamilyIndex = family_;
    check(vkCreateCommandPool(device_, &pool_info, nullptr, &command_pool_), "vkCreateCommandPool");
    auto cb_info =
        vkStruct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
    cb_info.commandPool = command_pool_;
    cb_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cb_info.commandBufferCount = 1;
    check(vkAllocateCommandBuffers(device_, &cb_info, &command_buffer_),
          "vkAllocateCommandBuffers");
    auto fence_info = vkStruct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
    check(vkCreateFence(device_, &fence_info, nullptr, &fence_), "vkCreateFence");

    // One descriptor set per kernel, with one storage-buffer descriptor per binding.
    VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 0};
    for (const KernelSpec& spec : kKernels) pool_size.descriptorCount += spec.bindings;
    auto dp_info =
        vkStruct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    dp_info.maxSets = kKernelCount;
    dp_info.poolSizeCount = 1;
    dp_info.pPoolSizes = &pool_size;
    check(vkCreateDescriptorPool(device_, &dp_info, nullptr, &descriptor_pool_),
          "vkCreateDescriptorPool");

    // Work-group width from the device limits: 64 where allowed.
    group_ = std::min<std::uint32_t>(
        {64u, limits_.maxComputeWorkGroupSize[0], limits_.maxComputeWorkGroupInvocations});
    for (const KernelSpec& spec : kKernels) makeKernel(spec, kernels_[kernelIndex(spec.id)]);
    throwOnValidationErrors();
  }

  void makeKernel(const KernelSpec& spec, Kernel& k) {
    auto sm = vkStruct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    sm.codeSize = spec.spirv_bytes;
    sm.pCode = spec.spirv;
    check(vkCreateShaderModule(device_, &sm, nullptr, &k.module), "vkCreateShaderModule");
    std::vector<VkDescriptorSetLayoutBinding> b(spec.bindings);
    for (std::uint32_t i = 0; i < spec.bindings; ++i)
      b[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    auto sl = vkStruct<VkDescriptorSetLayoutCreateInfo>(
        VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    sl.bindingCount = spec.bindings;
    sl.pBindings = b.data();
    check(vkCreateDescriptorSetLayout(device_, &sl, nullptr, &k.set_layout),
          "vkCreateDescriptorSetLayout");
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, spec.push_bytes};
    auto pl = vkStruct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &k.set_layout;
    pl.pushConstantRangeCount = 1;
    pl.pPushConstantRanges = &range;
    check(vkCreatePipelineLayout(device_, &pl, nullptr, &k.layout), "vkCreatePipelineLayout");
    VkSpecializationMapEntry entry{0, 0, sizeof(std::uint32_t)};
    VkSpecializationInfo group_size{1, &entry, sizeof(group_), &group_};
    auto cp = vkStruct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
    cp.stage = vkStruct<VkPipelineShaderStageCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
    cp.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cp.stage.module = k.module;
    cp.stage.pName = "main";
    cp.stage.pSpecializationInfo = &group_size;
    cp.layout = k.layout;
    check(vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &cp, nullptr, &k.pipeline),
          "vkCreateComputePipelines");
    auto ds = vkStruct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    ds.descriptorPool = descriptor_pool_;
    ds.descriptorSetCount = 1;
    ds.pSetLayouts = &k.set_layout;
    check(vkAllocateDescriptorSets(device_, &ds, &k.set), "vkAllocateDescriptorSets");
  }

  void fitsOneBuffer(std::size_t bytes, const char* what) const {
    if (bytes > max_range_)
      throw InputError(std::string("the ") + what + " (" + std::to_string(bytes) +
                       " bytes) exceeds the Vulkan device's maxStorageBufferRange (" +
                       std::to_string(max_range_) + ")");
  }

  // Grows `b` to at least `bytes`; a buffer that is large enough is reused as it is.
  void reserve(Buffer& b, VkDeviceSize bytes) {
    bytes = std::max<VkDeviceSize>(bytes, 4);
    if (bytes <= b.bytes) return;
    release(b);
    auto info = vkStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
    info.size = bytes;
    info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    check(vkCreateBuffer(device_, &info, nullptr, &b.buffer), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, b.buffer, &req);
    if (!(req.memoryTypeBits & (1u << memory_type_)))
      throw std::runtime_error("Vulkan: storage buffers cannot use the host-visible memory type");
    auto alloc = vkStruct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = memory_type_;
    check(vkAllocateMemory(device_, &alloc, nullptr, &b.memory), "vkAllocateMemory");
    check(vkBindBufferMemory(device_, b.buffer, b.memory, 0), "vkBindBufferMemory");
    check(vkMapMemory(device_, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped), "vkMapMemory");
    b.bytes = bytes;
  }

  void release(Buffer& b) {
    if (b.memory) vkFreeMemory(device_, b.memory, nullptr);  // unmaps implicitly
    if (b.buffer) vkDestroyBuffer(device_, b.buffer, nullptr);
    b = Buffer{};
  }

  // Binds `buffers` to kernel `id`'s bindings 0.., dispatches `invocations` and waits.
  void run(KernelId id, std::initializer_list<Buffer*> buffers, const Params& params,
           std::uint32_t invocations) {
    const KernelSpec& spec = kKernels[kernelIndex(id)];
    const Kernel& k = kernels_[kernelIndex(id)];
    CV_Assert(buffers.size() == spec.bindings && spec.push_bytes <= sizeof(Params));
    std::vector<VkDescriptorBufferInfo> infos;
    for (Buffer* b : buffers) infos.push_back({b->buffer, 0, b->bytes});
    std::vector<VkWriteDescriptorSet> writes(spec.bindings);
    for (std::uint32_t i = 0; i < spec.bindings; ++i) {
      writes[i] = vkStruct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
      writes[i].dstSet = k.set;
      writes[i].dstBinding = i;
      writes[i].descriptorCount = 1;
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[i].pBufferInfo = &infos[i];
    }
    vkUpdateDescriptorSets(device_, spec.bindings, writes.data(), 0, nullptr);

    // More groups than maxComputeWorkGroupCount[0] spill into y; flatIndex() undoes it.
    const std::uint32_t groups = std::max<std::uint32_t>(1, (invocations + group_ - 1) / group_);
    const std::uint32_t gx = std::min(groups, limits_.maxComputeWorkGroupCount[0]);
    const std::uint32_t gy = (groups + gx - 1) / gx;
    if (gy > limits_.maxComputeWorkGroupCount[1])
      throw InputError("image too large for the Vulkan device's work-group count limits");

    auto begin = vkStruct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(command_buffer_, &begin), "vkBeginCommandBuffer");
    vkCmdBindPipeline(command_buffer_, VK_PIPELINE_BIND_POINT_COMPUTE, k.pipeline);
    vkCmdBindDescriptorSets(command_buffer_, VK_PIPELINE_BIND_POINT_COMPUTE, k.layout, 0, 1, &k.set,
                            0, nullptr);
    vkCmdPushConstants(command_buffer_, k.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, spec.push_bytes,
                       &params);
    vkCmdDispatch(command_buffer_, gx, gy, 1);
    // The shader's writes must be made visible to the host's reads of the mapped memory.
    auto barrier = vkStruct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(command_buffer_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
    check(vkEndCommandBuffer(command_buffer_), "vkEndCommandBuffer");
    auto submit = vkStruct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &command_buffer_;
    check(vkQueueSubmit(queue_, 1, &submit, fence_), "vkQueueSubmit");
    check(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    check(vkResetFences(device_, 1, &fence_), "vkResetFences");
    throwOnValidationErrors();
  }

  void throwOnValidationErrors() {
    if (instance_->errors.empty()) return;
    const std::string first = instance_->errors.front();
    const std::size_t n = instance_->errors.size();
    instance_->errors.clear();
    throw std::runtime_error("Vulkan validation error (" + std::to_string(n) +
                             " in all): " + first);
  }

  void tearDown() {
    if (device_) {
      vkDeviceWaitIdle(device_);
      for (Buffer* b :
           {&gray_, &edge_, &edges_, &pattern_, &desc_, &in_[0], &in_[1], &in_[2], &in_[3], &in_[4],
            &in_[5], &cost_, &coarse_, &parabola_out_, &median_in_, &median_out_})
        release(*b);
      for (Kernel& k : kernels_) {  // the sets go with the pool
        if (k.pipeline) vkDestroyPipeline(device_, k.pipeline, nullptr);
        if (k.layout) vkDestroyPipelineLayout(device_, k.layout, nullptr);
        if (k.set_layout) vkDestroyDescriptorSetLayout(device_, k.set_layout, nullptr);
        if (k.module) vkDestroyShaderModule(device_, k.module, nullptr);
        k = Kernel{};
      }
      if (descriptor_pool_) vkDestroyDescriptorPool(device_, descriptor_pool_, nullptr);
      if (fence_) vkDestroyFence(device_, fence_, nullptr);
      if (command_pool_) vkDestroyCommandPool(device_, command_pool_, nullptr);
      vkDestroyDevice(device_, nullptr);
      device_ = VK_NULL_HANDLE;
    }
    // Errors reported while tearing down cannot be thrown from a destructor; say them instead.
    for (const std::string& e : instance_->errors)
      std::cerr << "vulkan validation error: " << e << "\n";
    instance_->errors.clear();
  }

  std::unique_ptr<Instance> instance_;
  VkPhysicalDevice physical_;
  VkPhysicalDeviceLimits limits_{};
  VkDeviceSize max_range_ = 0;
  std::string description_;
  std::uint32_t family_ = 0, memory_type_ = 0, group_ = 64;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer command_buffer_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkDescriptorPool descriptor_pool_ = VK_NULL_HANDLE;
  std::array<Kernel, kKernelCount> kernels_;  // indexed by KernelId, made from kKernels
  Buffer gray_, edge_, edges_, pattern_, desc_, in_[6], cost_, coarse_, parabola_out_, median_in_,
      median_out_;
};

}  // namespace

std::unique_ptr<ComputeBackend> makeVulkanBackend(const std::string& selector, bool gpu_only) {
  auto instance = std::make_unique<Instance>();
  std::vector<VkPhysicalDevice> candidates;
  std::vector<std::string> names;
  for (VkPhysicalDevice d : instance->devices()) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(d, &props);
    const bool gpu = props.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ||
                     props.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU;
    if (gpu_only && !gpu) continue;
    candidates.push_back(d);
    names.push_back(props.deviceName);
  }
  if (candidates.empty())
    throw InputError(gpu_only ? "no Vulkan GPU found" : "no Vulkan device found");
  const int index = selectDevice("Vulkan", names, selector);
  return std::make_unique<VulkanBackend>(std::move(instance), candidates[index]);
}

void listVulkanDevices(std::vector<DeviceInfo>& out, std::vector<std::string>* problems) {
  try {
    Instance instance;
    int index = 0;
    for (VkPhysicalDevice d : instance.devices()) {
      VkPhysicalDeviceProperties props;
      vkGetPhysicalDeviceProperties(d, &props);
      VkPhysicalDeviceMemoryProperties memory;
      vkGetPhysicalDeviceMemoryProperties(d, &memory);
      DeviceInfo info;
      info.api = "vulkan";
      info.index = index++;
      info.name = props.deviceName;
      info.type = typeName(props.deviceType);
      info.driver = "Vulkan " + versionText(props.apiVersion) + ", driver " +
                    std::to_string(props.driverVersion);
      info.max_work_group_size = props.limits.maxComputeWorkGroupInvocations;
      for (std::uint32_t h = 0; h < memory.memoryHeapCount; ++h)
        if (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
          info.global_memory =
              std::max<std::uint64_t>(info.global_memory, memory.memoryHeaps[h].size);
      info.local_memory = props.limits.maxComputeSharedMemorySize;
      info.max_allocation = props.limits.maxStorageBufferRange;
      out.push_back(info);
    }
  } catch (const std::exception& e) {
    if (problems) problems->push_back(std::string("Vulkan: ") + e.what());
  }
}

}  // namespace msstereo::backends
