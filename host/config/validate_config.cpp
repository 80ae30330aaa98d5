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
  require(c.aggregation.sgm_paths == 4 || c.aggregation.sgm_paths == 8, "aggregation.sgm_paths",
          "must be 4 or 8");
  require(c.aggregation.sgm_p2_edge >= 0 && c.aggregation.sgm_p2_edge <= 255,
          "aggregation.sgm_p2_edge", "must be 0..255");
  require(c.pixel.lr_tolerance >= 0 && c.pixel.lr_tolerance <= 8, "pixel.lr_tolerance",
          "must be 0..8");
  require(c.pixel.uniqueness >= 0 && c.pixel.uniqueness <= 1, "pixel.uniqueness", "must be 0..1");
  require(c.pixel.margin_full > 0 && c.pixel.margin_full <= 1, "pixel.margin_full",
          "must be in (0, 1]");
  require(c.pixel.fill == "plane" || c.pixel.fill == "none", "pixel.fill", "must be plane or none");
  require(c.pixel.plane_min_pixels >= 3, "pixel.plane_min_pixels", "must be >= 3");
  require(c.pixel.plane_inlier > 0, "pixel.plane_inlier", "must be > 0");
  require(c.pixel.min_confidence >= 0 && c.pixel.min_confidence <= 1, "pixel.min_confidence",
          "must be 0..1");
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
}

}  // namespace msstereo
