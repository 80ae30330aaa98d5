// createBackend / listDevices: the one place that knows which backends were built and the order
// "auto" tries them in (documented in backend.hpp).
#include <algorithm>
#include <cctype>

#include "backends/backend_internal.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace backends {

std::string lowerCase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

int selectDevice(const std::string& api, const std::vector<std::string>& names,
                 const std::string& selector) {
  if (names.empty()) return -1;
  if (selector.empty()) return 0;
  const bool numeric = std::all_of(selector.begin(), selector.end(),
                                   [](unsigned char c) { return std::isdigit(c) != 0; });
  if (numeric) {
    const long index = std::stol(selector);
    if (index < static_cast<long>(names.size())) return static_cast<int>(index);
  } else {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (lowerCase(names[i]).find(lowerCase(selector)) != std::string::npos)
        return static_cast<int>(i);
  }
  std::string known;
  for (std::size_t i = 0; i < names.size(); ++i)
    known += (i ? ", " : "") + std::to_string(i) + " '" + names[i] + "'";
  throw InputError("no " + api + " device matches --device '" + selector + "' (found: " + known +
                   "; see 'msstereo devices')");
}

}  // namespace backends

std::vector<std::string> builtBackends() {
  std::vector<std::string> names = {"cpu"};
#ifdef MSSTEREO_WITH_OPENCL
  names.push_back("opencl");
#endif
#ifdef MSSTEREO_WITH_VULKAN
  names.push_back("vulkan");
#endif
  names.push_back("auto");
  return names;
}

std::unique_ptr<ComputeBackend> createBackend(const std::string& name, const std::string& device) {
  if (name == "cpu") return backends::makeCpuBackend();
#ifdef MSSTEREO_WITH_OPENCL
  if (name == "opencl") return backends::makeOpenclBackend(device, false);
#endif
#ifdef MSSTEREO_WITH_VULKAN
  if (name == "vulkan") return backends::makeVulkanBackend(device, false);
#endif
  if (name == "auto") {
    // A GPU if there is one that works; any failure of a candidate (no driver, no GPU, a kernel
    // that does not build) moves on to the next, ending with the CPU reference, which always works.
#ifdef MSSTEREO_WITH_OPENCL
    try {
      return backends::makeOpenclBackend(device, true);
    } catch (const std::exception&) {
    }
#endif
#ifdef MSSTEREO_WITH_VULKAN
    try {
      return backends::makeVulkanBackend(device, true);
    } catch (const std::exception&) {
    }
#endif
    return backends::makeCpuBackend();
  }
  std::string known;
  for (const std::string& n : builtBackends()) known += (known.empty() ? "" : ", ") + n;
  if (name == "opencl" || name == "vulkan")
    throw InputError("backend '" + name + "' was not built (CMake option MSSTEREO_WITH_" +
                     (name == "opencl" ? std::string("OPENCL") : std::string("VULKAN")) +
                     "=OFF); built: " + known);
  throw InputError("unknown backend '" + name + "' (built: " + known + ")");
}

std::vector<DeviceInfo> listDevices(std::vector<std::string>* problems) {
  std::vector<DeviceInfo> out;
#ifdef MSSTEREO_WITH_OPENCL
  backends::listOpenclDevices(out, problems);
#endif
#ifdef MSSTEREO_WITH_VULKAN
  backends::listVulkanDevices(out, problems);
#endif
  (void)problems;
  return out;
}

}  // namespace msstereo
