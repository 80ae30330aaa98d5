// `msstereo devices`: what the opencl and vulkan backends would find, so a --device choice (and a
// missing driver) can be checked before processing anything.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "msstereo/backend.hpp"

namespace msstereo::cli {
namespace {

std::string bytesText(std::uint64_t b) {
  char text[32];
  if (b >= (std::uint64_t{1} << 30))
    std::snprintf(text, sizeof text, "%.1f GiB", static_cast<double>(b) / (1 << 30));
  else if (b >= (std::uint64_t{1} << 20))
    std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(b) / (1 << 20));
  else
    std::snprintf(text, sizeof text, "%.1f KiB", static_cast<double>(b) / (1 << 10));
  return text;
}

}  // namespace

int devicesCommand(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "--help") != args.end()) {
    std::cout << devicesUsage();
    return 0;
  }
  Arguments a("devices", args, {}, {"--json"});
  std::vector<std::string> problems;
  const std::vector<DeviceInfo> devices = listDevices(&problems);
  if (a.has("--json")) {
    nlohmann::json j;
    j["devices"] = nlohmann::json::array();
    for (const DeviceInfo& d : devices)
      j["devices"].push_back({{"api", d.api},
                              {"index", d.index},
                              {"name", d.name},
                              {"type", d.type},
                              {"driver", d.driver},
                              {"max_work_group_size", d.max_work_group_size},
                              {"global_memory", d.global_memory},
                              {"local_memory", d.local_memory},
                              {"max_allocation", d.max_allocation}});
    j["problems"] = problems;
    j["backends"] = builtBackends();
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  for (const DeviceInfo& d : devices) {
    std::cout << d.api << " " << d.index << ": " << d.name << " (" << d.type << "; " << d.driver
              << ")\n"
              << "    max work-group " << d.max_work_group_size << ", global memory "
              << bytesText(d.global_memory) << ", local memory " << bytesText(d.local_memory)
              << ", max buffer " << bytesText(d.max_allocation) << "\n";
  }
  for (const std::string& p : problems) std::cout << "not available: " << p << "\n";
  if (devices.empty()) std::cout << "no compute devices found; '--backend cpu' needs none\n";
  std::string built;
  for (const std::string& b : builtBackends()) built += (built.empty() ? "" : ", ") + b;
  std::cout << "backends built: " << built << "\n";
  return 0;
}

}  // namespace msstereo::cli
