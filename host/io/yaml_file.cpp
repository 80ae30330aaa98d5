#include "io/yaml_file.hpp"

#include <set>

#include "common/control_bytes.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo::detail {
namespace {

// Far above any config, scene or calibration file; a bigger one is a mistake, not a config.
constexpr std::uintmax_t kMaxYamlBytes = 16u << 20;

void checkKeys(const YAML::Node& node, const std::string& where, int depth) {
  // Deeper nesting than this is no file of ours and would only risk the stack.
  if (depth > 64) throw InputError(where + ": nested more than 64 levels deep");
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string line = std::to_string(kv.first.Mark().line + 1);
      if (!kv.first.IsScalar())
        throw InputError(where + " line " + line + ": a key must be a plain name, not a " +
                         (kv.first.IsSequence() ? "list"
                          : kv.first.IsMap()    ? "mapping"
                                                : "null"));
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second)
        throw InputError(where + " line " + line + ": key '" + key + "' appears twice");
      checkKeys(kv.second, where, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) checkKeys(item, where, depth + 1);
  }
}

// YAML allows no C0 control character but tab, line feed and carriage return, nor DEL; yaml-cpp
// does not check, and keeps a NUL inside a value: `device: or<NUL>` loaded as a 3-byte name that
// printed and loaded back as "or" (found by the config fuzz harness).
void refuseControlCharacters(const std::string& text, const std::string& where) {
  int line = 1;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') ++line;
    if (isForbiddenControlByte(c)) {
      static const char* const hex = "0123456789ABCDEF";
      throw InputError(where + " line " + std::to_string(line) + ": control character 0x" +
                       hex[c >> 4] + hex[c & 15] +
                       " (YAML allows only tab, line feed and carriage return)");
    }
  }
}

}  // namespace

YAML::Node parseYamlText(const std::string& text, const std::string& what,
                         const std::string& name) {
  const std::string where = what + " '" + name + "'";
  refuseControlCharacters(text, where);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": not valid YAML (" + e.msg + ", line " +
                     std::to_string(e.mark.line + 1) + ")");
  }
  checkKeys(root, where, 0);
  return root;
}

YAML::Node loadYamlFile(const std::string& path, const std::string& what) {
  return parseYamlText(readRegularFile(path, what, kMaxYamlBytes), what, path);
}

}  // namespace msstereo::detail
