// Reading a YAML file the one safe way every loader uses (config, scene, capture, camera_info):
// regular files only (a FIFO would block forever), a size cap, parse errors as InputError naming
// the file, and every mapping key checked to be a plain scalar that appears once (yaml-cpp keeps
// the first of two equal keys and throws a bare exception for a complex key like `? [a, b]`).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace msstereo::detail {

/// Loads `path`; errors read "WHAT 'PATH': problem". An empty file gives a null node.
YAML::Node loadYamlFile(const std::string& path, const std::string& what);

/// Parses YAML text with the same key checks; `name` is used in messages in place of a path.
YAML::Node parseYamlText(const std::string& text, const std::string& what, const std::string& name);

}  // namespace msstereo::detail
