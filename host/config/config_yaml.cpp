// YAML form of the Config. One table (visitConfig) lists every key once, with its comment, so the
// loader, the printer and the README cannot drift apart.
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "msstereo/config.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

// Calls v.section(name, comment) and v.field(key, ref, comment) for every tunable, in order.
template <class V>
void visitConfig(Config& c, V& v) {
  v.field("max_disparity", c.max_disparity, "disparities 0..max are searched (paper: 100)");
  v.field("backend", c.backend, "compute backend: cpu | opencl | vulkan | auto");
  v.field("device", c.device, "backend device: index (0 = first) or part of the name");
  v.field("threads", c.threads, "worker threads for CPU stages, 0 = all cores");
  v.section("sky", "sky mask (Algorithm 1)");
  v.field("enabled", c.sky.enabled, "compute the sky mask");
  v.field("downscale", c.sky.downscale, "shrink factor before blur and HSV");
  v.field("blur_sigma", c.sky.blur_sigma, "Gaussian sigma on the small image");
  v.field("blue_hue_min", c.sky.blue_hue_min, "OpenCV hue (0..179) range of bluish sky");
  v.field("blue_hue_max", c.sky.blue_hue_max, "");
  v.field("blue_saturation_max", c.sky.blue_saturation_max, "more saturated blue is an object");
  v.field("grey_saturation_max", c.sky.grey_saturation_max, "grey or white (overcast) sky");
  v.field("value_min", c.sky.value_min, "minimum HSV value of sky");
  v.field("never_sky_below", c.sky.never_sky_below,
          "fraction of height below which nothing is sky");
  v.field("connected_to_top", c.sky.connected_to_top, "keep only sky regions touching the top");
  v.field("edge_max", c.sky.edge_max, "no sky within 2 px of an edge stronger than this, 0 = off");
  v.section("enhance", "enhanceImage: CLAHE and median filter");
  v.field("clahe_clip", c.enhance.clahe_clip, "CLAHE clip limit");
  v.field("clahe_tiles", c.enhance.clahe_tiles, "CLAHE tiles per side");
  v.field("median_kernel", c.enhance.median_kernel, "median filter size, 0/1 = off");
  v.section("descriptor", "binary descriptors (64 bit)");
  v.field("local_radius", c.descriptor.local_radius, "local (Laplace) window radius");
  v.field("local_sigma", c.descriptor.local_sigma, "spread of the local pattern");
  v.field("area_radius", c.descriptor.area_radius, "area (Robinson) window radius");
  v.field("area_sigma", c.descriptor.area_sigma, "spread of the area pattern");
  v.field("local_weight", c.descriptor.local_weight, "weight of the local distance, area gets 1-w");
  v.section("aggregation", "cost aggregation (not in the paper)");
  v.field("method", c.aggregation.method, "none (paper) | box | sgm (box, then semi-global)");
  v.field("box_radius", c.aggregation.box_radius, "box window radius, 0 = off");
  v.field("sgm_p1", c.aggregation.sgm_p1, "penalty for a disparity change of 1 (0..255 scale)");
  v.field("sgm_p2", c.aggregation.sgm_p2, "penalty for larger disparity changes");
  v.section("segmentation", "mean-shift superpixels");
  v.field("downsample", c.segmentation.downsample, "shrink factor before mean shift");
  v.field("spatial_radius", c.segmentation.spatial_radius, "mean-shift spatial window");
  v.field("color_radius", c.segmentation.color_radius, "mean-shift colour window");
  v.field("merge_color_distance", c.segmentation.merge_color_distance,
          "join neighbours closer than this");
  v.field("min_region_pixels", c.segmentation.min_region_pixels, "smaller regions are merged");
  v.section("exclusion", "exclusion zones");
  v.field("gray_card_rows", c.exclusion.gray_card_rows, "rows covered by the gray card at the top");
  v.field("no_overlap_columns", c.exclusion.no_overlap_columns, "-1 = max disparity, 0 = none");
  v.section("superpixel", "superpixel disparity from histograms");
  v.field("minima_tolerance", c.superpixel.minima_tolerance,
          "near minima kept, fraction of cost scale");
  v.field("max_minima_per_pixel", c.superpixel.max_minima_per_pixel, "minima kept per pixel");
  v.field("cost_tolerance", c.superpixel.cost_tolerance, "mean-cost window above the minimum");
  v.field("histogram_bins", c.superpixel.histogram_bins, "bins over the disparity range");
  v.field("min_support", c.superpixel.min_support, "share of pixels the winning bin needs");
  v.section("refine_vote", "first refinement: voting among similar neighbours");
  v.field("iterations", c.refine_vote.iterations, "");
  v.field("hue_tolerance", c.refine_vote.hue_tolerance, "degrees");
  v.field("variance_ratio", c.refine_vote.variance_ratio, "");
  v.field("color_tolerance", c.refine_vote.color_tolerance, "mean BGR distance");
  v.field("disparity_tolerance", c.refine_vote.disparity_tolerance, "votes this close agree");
  v.field("min_agreement", c.refine_vote.min_agreement, "own value kept above this support share");
  v.section("refine_cluster", "second refinement: discontinuity clusters");
  v.field("enabled", c.refine_cluster.enabled, "");
  v.field("gradient_threshold", c.refine_cluster.gradient_threshold,
          "disparity step = cluster border");
  v.field("max_cluster_fraction", c.refine_cluster.max_cluster_fraction,
          "smaller clusters are suspects");
  v.field("keep_confident_thin", c.refine_cluster.keep_confident_thin,
          "keep well-matching small clusters");
  v.field("confident_cost", c.refine_cluster.confident_cost,
          "well-matching: mean cost below this share");
  v.section("subpixel", "subpixel disparity");
  v.field("search_radius", c.subpixel.search_radius,
          "per-pixel search around the superpixel value");
  v.section("ndvi", "NDVI classification");
  v.field("threshold", c.ndvi.threshold, "NDVI above this is vegetation");
  v.field("min_signal", c.ndvi.min_signal, "NIR+RED below this (0..1) gives no NDVI");
  v.section("traversability", "ground plane, bird's-eye grid, obstacles (ground frame, metres)");
  v.field("cell_size", c.traversability.cell_size, "grid cell side");
  v.field("range_min", c.traversability.range_min, "grid starts this far ahead");
  v.field("range_max", c.traversability.range_max, "grid ends this far ahead");
  v.field("lateral_extent", c.traversability.lateral_extent, "grid from -this to +this in x");
  v.field("min_points", c.traversability.min_points, "fewer points in a cell: unknown");
  v.field("min_confidence", c.traversability.min_confidence, "points below are left out, 0 = all");
  v.field("free_max_height", c.traversability.free_max_height, "free: nothing higher above ground");
  v.field("grass_max_height", c.traversability.grass_max_height,
          "higher vegetation is vegetation_high");
  v.field("solid_min_height", c.traversability.solid_min_height,
          "non-vegetation from here up may be solid");
  v.field("solid_min_points", c.traversability.solid_min_points, "high points a solid cell needs");
  v.field("solid_min_share", c.traversability.solid_min_share,
          "non-vegetation share of those points");
  v.field("solid_min_column", c.traversability.solid_min_column,
          "contiguous column a supported cell needs");
  v.field("ground_tolerance", c.traversability.ground_tolerance, "RANSAC inlier distance");
  v.field("rig_height_m", c.traversability.rig_height_m, "prior camera height, 0 = no prior");
  v.field("rig_pitch_deg", c.traversability.rig_pitch_deg, "prior downward pitch");
  v.field("prior_tolerance_deg", c.traversability.prior_tolerance_deg,
          "fit may tilt this far from the prior");
  v.field("prior_tolerance_m", c.traversability.prior_tolerance_m, "fit height vs prior height");
  v.field("vegetation_high_in_map", c.traversability.vegetation_high_in_map,
          "in traversability.pgm: occupied | free | unknown");
  v.end();
}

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
  void field(const std::string& key, T& ref, const std::string&) {
    const std::string full = section_name.empty() ? key : section_name + "." + key;
    known.insert(full);
    const YAML::Node n = lookup(key);
    if (!n.IsDefined()) return;
    try {
      ref = n.as<T>();
    } catch (const YAML::Exception&) {
      throw InputError("config '" + path + "': '" + full + "' must be " + typeName(ref));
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
  void field(const std::string& key, T& ref, const std::string& comment) {
    out << (in_section ? "  " : "") << key << ": " << format(ref);
    if (!comment.empty()) out << "  # " << comment;
    out << "\n";
  }
  static std::string format(bool b) { return b ? "true" : "false"; }
  static std::string format(int i) { return std::to_string(i); }
  static std::string format(double d) {
    std::ostringstream s;
    s.precision(10);
    s << d;
    std::string t = s.str();
    if (t.find_first_of(".e") == std::string::npos) t += ".0";
    return t;
  }
  static std::string format(const std::string& s) { return s; }
  void end() {}
};

}  // namespace

Config loadConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("config '" + path + "': file not found or not readable");
  Config config;
  Loader loader{path, {}, "", {}};
  try {
    loader.root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError("config '" + path + "': not valid YAML (" + std::string(e.what()) + ")");
  }
  if (loader.root.IsNull()) return config;  // an empty file means "all defaults"
  if (!loader.root.IsMap()) throw InputError("config '" + path + "': top level must be a mapping");
  visitConfig(config, loader);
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
  visitConfig(copy, printer);
  return printer.out.str();
}

}  // namespace msstereo
