// Config files (msstereo::io): YAML on top of the defaults, and back. The ranges and defaults
// come from one table (host/config/config_table.hpp), shared with validateConfig in the core.
#pragma once

#include <string>

#include "msstereo/config.hpp"

namespace msstereo {

/// Loads a YAML config on top of the defaults and checks it (validateConfig). Throws InputError
/// naming the file and the key.
Config loadConfig(const std::string& path);

/// The same without the range check, for callers that change keys after loading and then check
/// the complete Config once: `msstereo process` (its options, the calibration's gray card; the
/// Pipeline constructor checks), `capture --process`, the ROS node. Unknown keys, wrong types and
/// unknown choices still throw InputError naming the file and the key.
Config readConfigFile(const std::string& path);

/// The config as YAML text (every key, with comments), loadable by loadConfig.
std::string configToYaml(const Config& config);

}  // namespace msstereo
