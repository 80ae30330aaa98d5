// Range checks of the Config (ranges from the one table, config_table.hpp), so a bad value fails
// loudly with its name instead of producing a silently wrong disparity map.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "config/config_table.hpp"
#include "msstereo/backend.hpp"
#include "msstereo/config.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

void require(bool ok, const std::string& name, const std::string& what) {
  if (!ok) throw InputError("parameter '" + name + "' " + what);
}

// Checks every number of the table against its range; NaN fails every comparison and so is
// refused as well.
struct RangeChecker {
  std::string section_name;
  void section(const std::string& name, const std::string&) { section_name = name; }
  template <class T>
  void field(const std::string& key, const T& value, T lo, T hi, const std::string&) {
    if (value >= lo && value <= hi) return;
    std::ostringstream text;
    text << "must be " << lo << " .. " << hi << ", got " << value;
    require(false, section_name.empty() ? key : section_name + "." + key, text.str());
  }
  template <class T>
  void field(const std::string&, const T&, const std::string&) {}
  void end() {}
};

}  // namespace

void validateConfig(const Config& c) {
  RangeChecker ranges;
  detail::visitConfig(c, ranges);
  {
    const std::vector<std::string> built = builtBackends();
    std::string list;
    for (const std::string& b : built) list += (list.empty() ? "" : ", ") + b;
    const std::string name = toString(c.backend);
    require(std::find(built.begin(), built.end(), name) != built.end(), "backend",
            "must be one of the backends built: " + list + " (got '" + name + "')");
  }
  {
    const SecondCostConfig& s = c.second_cost;
    require(s.method == "self_similarity" || s.method == "gradient_census" || s.method == "census",
            "second_cost.method", "must be self_similarity, gradient_census or census");
    const int n = (2 * s.census_radius_x + 1) * (2 * s.census_radius_y + 1) - 1;
    require(n >= 1 && n <= 64, "second_cost.census_radius_x/census_radius_y",
            "the census window must have 1..64 neighbours (got " + std::to_string(n) + ")");
  }
  require(c.aggregation.sgm_p1 <= c.aggregation.sgm_p2, "aggregation.sgm_p1/sgm_p2",
          "need sgm_p1 <= sgm_p2");
  require(c.sky.blue_hue_min <= c.sky.blue_hue_max, "sky.blue_hue_min/blue_hue_max",
          "need blue_hue_min <= blue_hue_max");
  require(c.aggregation.sgm_paths == 4 || c.aggregation.sgm_paths == 8, "aggregation.sgm_paths",
          "must be 4 or 8");
  require(c.pixel.fill == "plane" || c.pixel.fill == "none", "pixel.fill", "must be plane or none");
  require(c.traversability.range_max > c.traversability.range_min,
          "traversability.range_min/range_max", "need range_min < range_max");
  require(c.traversability.grass_max_height >= c.traversability.free_max_height,
          "traversability.grass_max_height", "must be >= free_max_height");
  {
    const TraversabilityConfig& t = c.traversability;
    require((t.range_max - t.range_min) / t.cell_size * (2 * t.lateral_extent / t.cell_size) <= 4e6,
            "traversability.cell_size", "gives more than 4 million cells");
    require(t.vegetation_high_in_map == "occupied" || t.vegetation_high_in_map == "free" ||
                t.vegetation_high_in_map == "unknown",
            "traversability.vegetation_high_in_map", "must be occupied, free or unknown");
  }
}

}  // namespace msstereo
