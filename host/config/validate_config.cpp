// Range checks of the Config, so a bad value fails loudly with its name instead of producing a
// silently wrong disparity map.
#include <algorithm>
#include <cmath>
#include <string>

#include "msstereo/backend.hpp"
#include "msstereo/config.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

void require(bool ok, const std::string& name, const std::string& what) {
  if (!ok) throw InputError("parameter '" + name + "' " + what);
}

}  // namespace

void validateConfig(const Config& c) {
  require(c.max_disparity >= 1 && c.max_disparity <= 4096, "max_disparity", "must be 1..4096");
  {
    const std::vector<std::string> built = builtBackends();
    std::string list;
    for (const std::string& b : built) list += (list.empty() ? "" : ", ") + b;
    require(std::find(built.begin(), built.end(), c.backend) != built.end(), "backend",
            "must be one of the backends built: " + list + " (got '" + c.backend + "')");
  }
  require(c.threads >= 0, "threads", "must be >= 0");
  require(c.sky.downscale >= 1, "sky.downscale", "must be >= 1");
  require(c.sky.edge_max >= 0 && c.sky.edge_max <= 255, "sky.edge_max", "must be 0..255");
  require(c.sky.never_sky_below >= 0 && c.sky.never_sky_below <= 1, "sky.never_sky_below",
          "must be 0..1");
  require(c.enhance.clahe_clip > 0, "enhance.clahe_clip", "must be > 0");
  require(c.enhance.clahe_tiles >= 1, "enhance.clahe_tiles", "must be >= 1");
  require(c.enhance.median_kernel >= 0 && c.enhance.median_kernel <= 7, "enhance.median_kernel",
          "must be 0..7");
  require(c.descriptor.local_radius >= 1 && c.descriptor.local_radius <= 31,
          "descriptor.local_radius", "must be 1..31");
  require(c.descriptor.area_radius >= 1 && c.descriptor.area_radius <= 31, "descriptor.area_radius",
          "must be 1..31");
  require(c.descriptor.local_sigma > 0, "descriptor.local_sigma", "must be > 0");
  require(c.descriptor.area_sigma > 0, "descriptor.area_sigma", "must be > 0");
  require(c.descriptor.local_weight >= 0 && c.descriptor.local_weight <= 1,
          "descriptor.local_weight", "must be 0..1");
  // 7 is the aggregator's limit: larger windows overflow its 16-bit sums.
  require(c.aggregation.box_radius >= 0 && c.aggregation.box_radius <= 7, "aggregation.box_radius",
          "must be 0..7");
  require(c.aggregation.method == "none" || c.aggregation.method == "box" ||
              c.aggregation.method == "sgm",
          "aggregation.method", "must be none, box or sgm");
  require(c.aggregation.sgm_p1 >= 0 && c.aggregation.sgm_p1 <= c.aggregation.sgm_p2 &&
              c.aggregation.sgm_p2 <= 4096,
          "aggregation.sgm_p1/sgm_p2", "need 0 <= sgm_p1 <= sgm_p2 <= 4096");
  require(c.segmentation.downsample >= 1 && c.segmentation.downsample <= 16,
          "segmentation.downsample", "must be 1..16");
  require(c.segmentation.spatial_radius > 0, "segmentation.spatial_radius", "must be > 0");
  require(c.segmentation.color_radius > 0, "segmentation.color_radius", "must be > 0");
  require(c.exclusion.gray_card_rows >= 0, "exclusion.gray_card_rows", "must be >= 0");
  require(c.exclusion.no_overlap_columns >= -1, "exclusion.no_overlap_columns", "must be >= -1");
  require(c.superpixel.histogram_bins >= 1, "superpixel.histogram_bins", "must be >= 1");
  require(c.superpixel.max_minima_per_pixel >= 1, "superpixel.max_minima_per_pixel",
          "must be >= 1");
  require(c.superpixel.min_support >= 0 && c.superpixel.min_support <= 1, "superpixel.min_support",
          "must be 0..1");
  require(c.refine_vote.iterations >= 0, "refine_vote.iterations", "must be >= 0");
  require(c.refine_cluster.gradient_threshold > 0, "refine_cluster.gradient_threshold",
          "must be > 0");
  require(c.subpixel.search_radius >= 0, "subpixel.search_radius", "must be >= 0");
  require(c.ndvi.threshold >= -1 && c.ndvi.threshold <= 1, "ndvi.threshold", "must be -1..1");
  require(c.ndvi.min_signal >= 0, "ndvi.min_signal", "must be >= 0");
  {
    const TraversabilityConfig& t = c.traversability;
    require(t.cell_size >= 0.005 && t.cell_size <= 1, "traversability.cell_size",
            "must be 0.005..1");
    require(t.range_min >= 0 && t.range_max > t.range_min && t.range_max <= 100,
            "traversability.range_min/range_max", "need 0 <= range_min < range_max <= 100");
    require(t.lateral_extent > 0 && t.lateral_extent <= 100, "traversability.lateral_extent",
            "must be in (0, 100]");
    require((t.range_max - t.range_min) / t.cell_size * (2 * t.lateral_extent / t.cell_size) <= 4e6,
            "traversability.cell_size", "gives more than 4 million cells");
    require(t.min_points >= 1, "traversability.min_points", "must be >= 1");
    require(t.min_confidence >= 0 && t.min_confidence <= 1, "traversability.min_confidence",
            "must be 0..1");
    require(t.free_max_height >= 0, "traversability.free_max_height", "must be >= 0");
    require(t.solid_min_height > 0 && t.solid_min_height < 3, "traversability.solid_min_height",
            "must be in (0, 3)");
    require(t.grass_max_height >= t.free_max_height, "traversability.grass_max_height",
            "must be >= free_max_height");
    require(t.solid_min_points >= 1, "traversability.solid_min_points", "must be >= 1");
    require(t.solid_min_share >= 0 && t.solid_min_share <= 1, "traversability.solid_min_share",
            "must be 0..1");
    require(t.solid_min_column > 0 && t.solid_min_column < 3, "traversability.solid_min_column",
            "must be in (0, 3)");
    require(t.ground_tolerance > 0 && t.ground_tolerance <= 1, "traversability.ground_tolerance",
            "must be in (0, 1]");
    require(t.rig_height_m >= 0 && t.rig_height_m <= 20, "traversability.rig_height_m",
            "must be 0..20 (0 = no prior)");
    require(std::abs(t.rig_pitch_deg) <= 60, "traversability.rig_pitch_deg", "must be -60..60");
    require(t.prior_tolerance_deg > 0 && t.prior_tolerance_deg <= 90,
            "traversability.prior_tolerance_deg", "must be in (0, 90]");
    require(t.prior_tolerance_m > 0, "traversability.prior_tolerance_m", "must be > 0");
    require(t.vegetation_high_in_map == "occupied" || t.vegetation_high_in_map == "free" ||
                t.vegetation_high_in_map == "unknown",
            "traversability.vegetation_high_in_map", "must be occupied, free or unknown");
  }
}

}  // namespace msstereo
