// Minimal command-line parser for the subcommands: declared options only, so a typo is an error
// that names the option instead of being ignored.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "msstereo/types.hpp"

namespace msstereo::cli {

class Arguments {
 public:
  /// `with_value`: options that take a value ("--out DIR"); `flags`: options without one.
  Arguments(const std::string& command, const std::vector<std::string>& args,
            const std::set<std::string>& with_value, const std::set<std::string>& flags);

  bool has(const std::string& name) const { return values_.count(name) || flags_.count(name); }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  /// The value, or an InputError naming the option when it is absent.
  std::string require(const std::string& name) const;
  int getInt(const std::string& name, int fallback) const;
  double getDouble(const std::string& name, double fallback) const;
  /// As above, and a given value outside lo..hi is an InputError naming the option and range.
  int getInt(const std::string& name, int fallback, int lo, int hi) const;
  double getDouble(const std::string& name, double fallback, double lo, double hi) const;
  /// A seed: any integer 0 .. 2^32 - 1, as scene files accept.
  std::uint32_t getUint32(const std::string& name, std::uint32_t fallback) const;

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

}  // namespace msstereo::cli
