// `msstereo cameras`: the cameras Aravis sees, with the ids `capture` takes.
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "msstereo/acquisition.hpp"

namespace msstereo::cli {

int camerasCommand(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "--help") != args.end()) {
    std::cout << camerasUsage();
    return 0;
  }
  Arguments a("cameras", args, {}, {"--json", "--fake"});
  const std::vector<CameraInfo> cameras = listCameras(a.has("--fake"));
  if (a.has("--json")) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& c : cameras)
      j.push_back({{"id", c.id},
                   {"vendor", c.vendor},
                   {"model", c.model},
                   {"serial", c.serial},
                   {"protocol", c.protocol},
                   {"address", c.address}});
    std::cout << nlohmann::json{{"cameras", j}}.dump(2) << "\n";
    return 0;
  }
  if (cameras.empty()) std::cout << "no cameras found\n";
  for (const auto& c : cameras)
    std::cout << c.id << "  (" << c.vendor << " " << c.model << ", serial " << c.serial << ", "
              << c.protocol << (c.address.empty() ? "" : " " + c.address) << ")\n";
  return 0;
}

}  // namespace msstereo::cli
