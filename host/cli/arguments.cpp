#include "cli/arguments.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace msstereo::cli {

Arguments::Arguments(const std::string& command, const std::vector<std::string>& args,
                     const std::set<std::string>& with_value, const std::set<std::string>& flags)
    : command_(command) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    // An option given twice is an error: "the last one wins" hides a typo in a long command.
    if (values_.count(a) || flags_.count(a))
      throw InputError(command_ + ": option " + a + " is given more than once");
    if (with_value.count(a)) {
      if (i + 1 >= args.size() || (args[i + 1].rfind("--", 0) == 0 && args[i + 1].size() > 2))
        throw InputError(command_ + ": option " + a + " needs a value");
      values_[a] = args[++i];
    } else if (flags.count(a)) {
      flags_.insert(a);
    } else if (a.rfind("-", 0) == 0) {
      throw InputError(command_ + ": unknown option '" + a + "' (see 'msstereo " + command_ +
                       " --help')");
    } else {
      throw InputError(command_ + ": unexpected argument '" + a + "'");
    }
  }
}

std::string Arguments::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

std::string Arguments::require(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw InputError(command_ + ": missing required option " + name);
  return it->second;
}

int Arguments::getInt(const std::string& name, int fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  const long v = std::strtol(it->second.c_str(), &end, 10);
  if (end == it->second.c_str() || *end != '\0' || v < -1000000000L || v > 1000000000L)
    throw InputError(command_ + ": option " + name + " must be an integer, got '" + it->second +
                     "'");
  return static_cast<int>(v);
}

double Arguments::getDouble(const std::string& name, double fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v))
    throw InputError(command_ + ": option " + name + " must be a number, got '" + it->second + "'");
  return v;
}

}  // namespace msstereo::cli

namespace msstereo::cli {

int Arguments::getInt(const std::string& name, int fallback, int lo, int hi) const {
  const int v = getInt(name, fallback);
  if (has(name) && (v < lo || v > hi))
    throw InputError(command_ + ": option " + name + " must be " + std::to_string(lo) + " .. " +
                     std::to_string(hi) + ", got " + get(name));
  return v;
}

double Arguments::getDouble(const std::string& name, double fallback, double lo, double hi) const {
  const double v = getDouble(name, fallback);
  if (has(name) && !(v >= lo && v <= hi)) {
    std::ostringstream text;
    text << command_ << ": option " << name << " must be " << lo << " .. " << hi << ", got "
         << get(name);
    throw InputError(text.str());
  }
  return v;
}

std::uint32_t Arguments::getUint32(const std::string& name, std::uint32_t fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  const std::string& t = it->second;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(t.c_str(), &end, 10);
  if (t.empty() || t[0] == '-' || end == t.c_str() || *end != '\0' || errno != 0 ||
      v > 0xFFFFFFFFull)
    throw InputError(command_ + ": option " + name + " must be an integer 0 .. 4294967295, got '" +
                     t + "'");
  return static_cast<std::uint32_t>(v);
}

}  // namespace msstereo::cli
