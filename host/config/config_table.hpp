// The one table of every Config key: name, reference, allowed range (numbers) and comment. The
// YAML loader, validateConfig and --print-config all walk this table, so a key's range cannot
// drift between what is loaded, what is checked and what is documented.
//
// Adding a key is one line here: v.field("key", c.section.key, LO, HI, "comment") for a number
// (LO..HI inclusive; NaN and inf are always refused), v.field("key", c.section.key, "comment")
// for a bool or a string. Checks that involve more than one key stay in validateConfig.
#pragma once

#include "msstereo/config.hpp"

namespace msstereo::detail {

// Calls v.section(name, comment), v.field(key, ref, lo, hi, comment) for numbers and
// v.field(key, ref, comment) for bools and strings, for every tunable in order, then v.end().
// Ranges are what the stages handle correctly and in bounded time, not what is sensible for one
// data set: e.g. a pattern sigma below 0.25 px makes drawPattern loop (all offsets 0), 1024 threads
// is far above any machine this runs on and below where TBB fails.
template <class C, class V>
void visitConfig(C& c, V& v) {
  v.field("max_disparity", c.max_disparity, 1, 4096,
          "disparities 0..max are searched (paper: 100)");
  v.field("backend", c.backend, "compute backend: cpu | opencl | vulkan | auto");
  v.field("device", c.device, "backend device: index (0 = first) or part of the name");
  v.field("threads", c.threads, 0, 1024, "worker threads for CPU stages, 0 = all cores");
  v.section("sky", "sky mask (Algorithm 1)");
  v.field("enabled", c.sky.enabled, "compute the sky mask");
  v.field("downscale", c.sky.downscale, 1, 16, "shrink factor before blur and HSV");
  v.field("blur_sigma", c.sky.blur_sigma, 0.0, 20.0, "Gaussian sigma on the small image, 0 = off");
  v.field("blue_hue_min", c.sky.blue_hue_min, 0, 179, "OpenCV hue (0..179) range of bluish sky");
  v.field("blue_hue_max", c.sky.blue_hue_max, 0, 179, "");
  v.field("blue_saturation_max", c.sky.blue_saturation_max, 0, 255,
          "more saturated blue is an object");
  v.field("grey_saturation_max", c.sky.grey_saturation_max, 0, 255, "grey or white (overcast) sky");
  v.field("value_min", c.sky.value_min, 0, 255, "minimum HSV value of sky");
  v.field("never_sky_below", c.sky.never_sky_below, 0.0, 1.0,
          "fraction of height below which nothing is sky");
  v.field("connected_to_top", c.sky.connected_to_top, "keep only sky regions touching the top");
  v.field("edge_max", c.sky.edge_max, 0, 255,
          "no sky within 2 px of an edge stronger than this, 0 = off");
  v.field("texture_max", c.sky.texture_max, 0, 255,
          "no sky where the RGB texture (small image; NIR: most of a superpixel) exceeds this, 0 = "
          "off");
  v.field("blue_nir_ratio_max", c.sky.blue_nir_ratio_max, 0.0, 10.0,
          "bluish sky only where NIR <= this x blue (clear sky is dark in NIR)");
  v.field("find_gray_card", c.sky.find_gray_card,
          "flood from below a uniform dark band across the top (the gray card)");
  v.field("matched_share_max", c.sky.matched_share_max, 0.0, 1.0,
          "a sky superpixel with more reliable near matches than this share is a surface, 1 = off");
  v.field("matched_min_disparity", c.sky.matched_min_disparity, 0, 4096,
          "a reliable match at this disparity or more is nearer than the sky");
  v.section("enhance", "enhanceImage: CLAHE and median filter");
  v.field("clahe_clip", c.enhance.clahe_clip, 0.01, 256.0, "CLAHE clip limit");
  v.field("clahe_tiles", c.enhance.clahe_tiles, 1, 64, "CLAHE tiles per side");
  v.field("median_kernel", c.enhance.median_kernel, 0, 7, "median filter size, 0/1 = off");
  v.section("descriptor", "binary descriptors (64 bit)");
  v.field("local_radius", c.descriptor.local_radius, 1, 31, "local (Laplace) window radius");
  v.field("local_sigma", c.descriptor.local_sigma, 0.25, 64.0, "spread of the local pattern");
  v.field("area_radius", c.descriptor.area_radius, 1, 31, "area (Robinson) window radius");
  v.field("area_sigma", c.descriptor.area_sigma, 0.25, 64.0, "spread of the area pattern");
  v.field("local_weight", c.descriptor.local_weight, 0.0, 1.0,
          "weight of the local distance, area gets 1-w");
  v.section("second_cost", "matcher v2: a band-robust cost fused with the descriptor cost");
  v.field("enabled", c.second_cost.enabled, "blend it in (not with aggregation.method none)");
  v.field("method", c.second_cost.method, "self_similarity | gradient_census | census");
  v.field("census_radius_x", c.second_cost.census_radius_x, 0, 4, "census window half width");
  v.field("census_radius_y", c.second_cost.census_radius_y, 0, 3,
          "census window half height, <= 64 neighbours");
  v.field("ss_radius", c.second_cost.ss_radius, 1, 16, "self-similarity rings: radius r and 2r");
  v.field("ss_box_radius", c.second_cost.ss_box_radius, 0, 3, "self-similarity box half size");
  v.field("weight", c.second_cost.weight, 0.0, 1.0, "share of the second cost, descriptor 1-w");
  v.field("colour_model", c.second_cost.colour_model,
          "RGB side: half the bits from the NIR image a per-frame colour model predicts");
  v.field("colour_model_flat_ratio", c.second_cost.colour_model_flat_ratio, 0.0, 1.0,
          "gray bits only where the prediction's texture < this x the gray's, 0 = off");
  v.section("aggregation", "cost aggregation (not in the paper)");
  v.field("method", c.aggregation.method, "none (paper) | box | sgm (box, then semi-global)");
  // 7 is the aggregator's limit: larger windows overflow its 16-bit sums.
  v.field("box_radius", c.aggregation.box_radius, 0, 7,
          "box window radius (cross: arm length), 0 = off");
  v.field("box_edge", c.aggregation.box_edge, 0, 255,
          "> 0: cross window whose arms stop at RGB steps >= this, 0 = square box");
  v.field("sgm_p1", c.aggregation.sgm_p1, 0, 4096,
          "penalty for a disparity change of 1 (0..255 scale)");
  v.field("sgm_p2", c.aggregation.sgm_p2, 0, 4096, "penalty for larger changes, >= sgm_p1");
  v.field("sgm_paths", c.aggregation.sgm_paths, 4, 8, "semi-global scan lines: 4 or 8");
  v.field("sgm_p2_edge", c.aggregation.sgm_p2_edge, 0, 255,
          "P2 falls to P1 across RGB steps >= this (borders), 0 = constant");
  v.section("pixel", "matcher v2: per-pixel winners, left-right check, superpixel planes");
  v.field("enabled", c.pixel.enabled, "false = the paper's superpixel value everywhere");
  v.field("lr_tolerance", c.pixel.lr_tolerance, 0, 8, "left-right check tolerance (px)");
  v.field("uniqueness", c.pixel.uniqueness, 0.0, 1.0,
          "min (c2 - c1) / c2 to keep a pixel's own winner");
  v.field("margin_full", c.pixel.margin_full, 0.001, 1.0, "margin at which confidence reaches 1");
  v.field("fill", c.pixel.fill, "unreliable pixels: plane (superpixel plane) | none (NaN)");
  v.field("plane_min_pixels", c.pixel.plane_min_pixels, 3, 1000000,
          "reliable pixels needed for a plane");
  v.field("plane_inlier", c.pixel.plane_inlier, 0.01, 64.0, "RANSAC inlier distance (px)");
  v.field("speckle_size", c.pixel.speckle_size, 0, 1000000,
          "with fill_holes: smaller islands (steps <= 1 px) are removed, 0 = off");
  v.field("fill_holes", c.pixel.fill_holes,
          "still empty pixels (border, holes; not sky) take the neighbours' median");
  v.field("fill_occluded", c.pixel.fill_occluded,
          "with fill_holes: occluded rejected pixels take the background side");
  v.field("snap_radius", c.pixel.snap_radius, 0, 64,
          "with fill_holes: depth steps move this far (px) onto colour edges, 0 = off");
  v.field("refine_guesses", c.pixel.refine_guesses,
          "with fill_holes: guesses take the colour-weighted median of reliable neighbours");
  v.field("min_confidence", c.pixel.min_confidence, 0.0, 1.0,
          "drop disparities below this confidence");
  v.section("segmentation", "mean-shift superpixels");
  v.field("downsample", c.segmentation.downsample, 1, 16, "shrink factor before mean shift");
  v.field("spatial_radius", c.segmentation.spatial_radius, 0.5, 64.0, "mean-shift spatial window");
  v.field("color_radius", c.segmentation.color_radius, 0.5, 255.0, "mean-shift colour window");
  v.field("merge_color_distance", c.segmentation.merge_color_distance, 0.0, 442.0,
          "join neighbours closer than this");
  v.field("min_region_pixels", c.segmentation.min_region_pixels, 0, 1000000,
          "smaller regions are merged");
  v.section("exclusion", "exclusion zones");
  v.field("gray_card_rows", c.exclusion.gray_card_rows, 0, 4096,
          "rows covered by the gray card at the top, below the image height");
  v.field("no_overlap_columns", c.exclusion.no_overlap_columns, -1, 4096,
          "-1 = max disparity, 0 = none");
  v.section("superpixel", "superpixel disparity from histograms");
  v.field("minima_tolerance", c.superpixel.minima_tolerance, 0.0, 1.0,
          "near minima kept, fraction of cost scale");
  v.field("max_minima_per_pixel", c.superpixel.max_minima_per_pixel, 1, 64,
          "minima kept per pixel");
  v.field("cost_tolerance", c.superpixel.cost_tolerance, 0.0, 1.0,
          "mean-cost window above the minimum");
  v.field("histogram_bins", c.superpixel.histogram_bins, 1, 4096, "bins over the disparity range");
  v.field("min_support", c.superpixel.min_support, 0.0, 1.0,
          "share of pixels the winning bin needs");
  v.section("refine_vote", "first refinement: voting among similar neighbours");
  v.field("iterations", c.refine_vote.iterations, 0, 100, "");
  v.field("hue_tolerance", c.refine_vote.hue_tolerance, 0.0, 180.0, "degrees");
  v.field("variance_ratio", c.refine_vote.variance_ratio, 1.0, 1e6, "");
  v.field("color_tolerance", c.refine_vote.color_tolerance, 0.0, 442.0, "mean BGR distance");
  v.field("disparity_tolerance", c.refine_vote.disparity_tolerance, 0.0, 4096.0,
          "votes this close agree");
  v.field("min_agreement", c.refine_vote.min_agreement, 0.0, 1.0,
          "own value kept above this support share");
  v.section("refine_cluster", "second refinement: discontinuity clusters");
  v.field("enabled", c.refine_cluster.enabled, "");
  v.field("gradient_threshold", c.refine_cluster.gradient_threshold, 0.01, 4096.0,
          "disparity step = cluster border");
  v.field("max_cluster_fraction", c.refine_cluster.max_cluster_fraction, 0.0, 1.0,
          "smaller clusters are suspects");
  v.field("keep_confident_thin", c.refine_cluster.keep_confident_thin,
          "keep well-matching small clusters");
  v.field("confident_cost", c.refine_cluster.confident_cost, 0.0, 1.0,
          "well-matching: mean cost below this share");
  v.section("subpixel", "subpixel disparity");
  v.field("search_radius", c.subpixel.search_radius, 0, 64,
          "per-pixel search around the superpixel value");
  v.section("ndvi", "NDVI classification");
  v.field("threshold", c.ndvi.threshold, -1.0, 1.0, "NDVI above this is vegetation");
  v.field("min_signal", c.ndvi.min_signal, 0.0, 2.0, "NIR+RED below this (0..1) gives no NDVI");
  v.section("traversability", "ground plane, bird's-eye grid, obstacles (ground frame, metres)");
  v.field("cell_size", c.traversability.cell_size, 0.005, 1.0, "grid cell side");
  v.field("range_min", c.traversability.range_min, 0.0, 100.0, "grid starts this far ahead");
  v.field("range_max", c.traversability.range_max, 0.01, 100.0,
          "grid ends this far ahead, > range_min");
  v.field("lateral_extent", c.traversability.lateral_extent, 0.01, 100.0,
          "grid from -this to +this in x");
  v.field("min_points", c.traversability.min_points, 1, 1000000, "fewer points in a cell: unknown");
  v.field("min_confidence", c.traversability.min_confidence, 0.0, 1.0,
          "points below are left out, 0 = all");
  v.field("free_max_height", c.traversability.free_max_height, 0.0, 10.0,
          "free: nothing higher above ground");
  v.field("grass_max_height", c.traversability.grass_max_height, 0.0, 10.0,
          "higher vegetation is vegetation_high, >= free_max_height");
  v.field("solid_min_height", c.traversability.solid_min_height, 0.001, 2.999,
          "non-vegetation from here up may be solid");
  v.field("solid_min_points", c.traversability.solid_min_points, 1, 1000000,
          "high points a solid cell needs");
  v.field("solid_min_share", c.traversability.solid_min_share, 0.0, 1.0,
          "non-vegetation share of those points");
  v.field("solid_min_column", c.traversability.solid_min_column, 0.001, 2.999,
          "contiguous column a supported cell needs");
  v.field("ground_tolerance", c.traversability.ground_tolerance, 0.001, 1.0,
          "RANSAC inlier distance");
  v.field("rig_height_m", c.traversability.rig_height_m, 0.0, 20.0,
          "prior camera height, 0 = no prior");
  v.field("rig_pitch_deg", c.traversability.rig_pitch_deg, -60.0, 60.0, "prior downward pitch");
  v.field("prior_tolerance_deg", c.traversability.prior_tolerance_deg, 0.01, 90.0,
          "fit may tilt this far from the prior");
  v.field("prior_tolerance_m", c.traversability.prior_tolerance_m, 0.001, 100.0,
          "fit height vs prior height");
  v.field("vegetation_high_in_map", c.traversability.vegetation_high_in_map,
          "in traversability.pgm: occupied | free | unknown");
  v.end();
}

}  // namespace msstereo::detail
