// YAML form of the Config. One table (config/config_table.hpp) lists every key once, with its
// range and comment, so the loader, the checks, the printer and the README cannot drift apart.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>
#include <type_traits>

#include "config/config_table.hpp"
#include "io/yaml_file.hpp"
#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

std::string typeName(const bool&) {
  return "a boolean";
}
std::string typeName(const int&) {
  return "an integer";
}
std::string typeName(const double&) {
  return "a number";
}
std::string typeName(const std::string&) {
  return "a string";
}
template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
std::string typeName(const E&) {
  return "a string";
}

struct Loader {
  const std::string& path;
  YAML::Node root;
  std::string section_name;
  std::set<std::string> known;

  // Look-ups go through const nodes only: yaml-cpp's non-const operator[] inserts missing keys.
  YAML::Node lookup(const std::string& key) const {
    const YAML::Node& r = root;
    if (section_name.empty()) return r[key];
    const YAML::Node sec = r[section_name];
    if (!sec.IsDefined() || sec.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    return sec[key];
  }
  void section(const std::string& name, const std::string&) {
    section_name = name;
    known.insert(name);
    const YAML::Node& r = root;
    const YAML::Node sec = r[name];
    if (sec.IsDefined() && !sec.IsNull() && !sec.IsMap())
      throw InputError("config '" + path + "': '" + name + "' must be a mapping of keys");
  }
  template <class T>
  void field(const std::string& key, T& ref, T, T, const std::string& comment) {
    field(key, ref, comment);
  }
  template <class T>
  void field(const std::string& key, T& ref, const std::string&) {
    const std::string full = section_name.empty() ? key : section_name + "." + key;
    known.insert(full);
    const YAML::Node n = lookup(key);
    if (!n.IsDefined()) return;
    try {
      if constexpr (std::is_enum_v<T>) {
        // A choice: parsed here, once; an unknown spelling names the key and the choices.
        parseChoice(n.as<std::string>(), ref);
      } else {
        ref = n.as<T>();
      }
    } catch (const YAML::Exception&) {
      throw InputError("config '" + path + "': '" + full + "' must be " + typeName(ref));
    } catch (const InputError& e) {
      throw InputError("config '" + path + "': " + e.what());
    }
  }
  void end() {}
};

struct Printer {
  std::ostringstream out;
  bool in_section = false;
  void section(const std::string& name, const std::string& comment) {
    out << "\n" << name << ":  # " << comment << "\n";
    in_section = true;
  }
  template <class T>
  void field(const std::string& key, T& ref, T lo, T hi, const std::string& comment) {
    field(key, ref,
          comment + (comment.empty() ? "" : " ") + "[" + format(lo) + " .. " + format(hi) + "]");
  }
  template <class T>
  void field(const std::string& key, T& ref, const std::string& comment) {
    out << (in_section ? "  " : "") << key << ": " << format(ref);
    if (!comment.empty()) out << "  # " << comment;
    out << "\n";
  }
  static std::string format(bool b) { return b ? "true" : "false"; }
  static std::string format(int i) { return std::to_string(i); }
  static std::string format(double d) {
    // YAML's spellings, so even an unchecked config prints as something --config reads back.
    if (std::isnan(d)) return ".nan";
    if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
    std::ostringstream s;
    s.precision(10);
    s << d;
    std::string t = s.str();
    if (t.find_first_of(".e") == std::string::npos) t += ".0";
    return t;
  }
  static std::string format(const std::string& s) { return s; }
  template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
  static std::string format(E choice) {
    return toString(choice);
  }
  void end() {}
};

}  // namespace

Config readConfigFile(const std::string& path) {
  Config config;
  Loader loader{path, detail::loadYamlFile(path, "config"), "", {}};
  if (loader.root.IsNull()) return config;  // an empty file means "all defaults"
  if (!loader.root.IsMap()) throw InputError("config '" + path + "': top level must be a mapping");
  detail::visitConfig(config, loader);
  for (const auto& kv : loader.root) {
    const std::string key = kv.first.as<std::string>();
    if (!loader.known.count(key))
      throw InputError("config '" + path + "': unknown key '" + key + "'");
    if (kv.second.IsMap())
      for (const auto& sub : kv.second) {
        const std::string full = key + "." + sub.first.as<std::string>();
        if (!loader.known.count(full))
          throw InputError("config '" + path + "': unknown key '" + full + "'");
      }
  }
  return config;
}

Config loadConfig(const std::string& path) {
  const Config config = readConfigFile(path);
  try {
    validateConfig(config);
  } catch (const InputError& e) {
    throw InputError("config '" + path + "': " + e.what());
  }
  return config;
}

std::string configToYaml(const Config& config) {
  Config copy = config;
  Printer printer;
  printer.out << "# msstereo pipeline configuration (msstereo process --config FILE)\n";
  detail::visitConfig(copy, printer);
  return printer.out.str();
}

}  // namespace msstereo
