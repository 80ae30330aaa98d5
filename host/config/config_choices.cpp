// The strings of the Config's enum keys. Each enum's spellings are listed once, in the order of
// its values, so parsing, printing and the error's list of choices cannot disagree.
#include <array>
#include <cstddef>
#include <string>

#include "msstereo/config.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

constexpr std::array<const char*, 3> kAggregationMethods = {"none", "box", "sgm"};
constexpr std::array<const char*, 4> kBackendKinds = {"cpu", "opencl", "vulkan", "auto"};

template <class E, std::size_t N>
void parseInto(const std::string& text, const char* key, const std::array<const char*, N>& names,
               E& out) {
  std::string list;
  for (std::size_t i = 0; i < N; ++i) {
    if (text == names[i]) {
      out = static_cast<E>(i);
      return;
    }
    list += (i ? ", " : "") + std::string(names[i]);
  }
  throw InputError(std::string("parameter '") + key + "' must be one of " + list + " (got '" +
                   text + "')");
}

template <class E, std::size_t N>
const char* nameOf(E value, const std::array<const char*, N>& names) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : "?";
}

}  // namespace

const char* toString(AggregationMethod method) {
  return nameOf(method, kAggregationMethods);
}
const char* toString(BackendKind backend) {
  return nameOf(backend, kBackendKinds);
}
void parseChoice(const std::string& text, AggregationMethod& out) {
  parseInto(text, "aggregation.method", kAggregationMethods, out);
}
void parseChoice(const std::string& text, BackendKind& out) {
  parseInto(text, "backend", kBackendKinds, out);
}

}  // namespace msstereo
