// Every tunable of the pipeline in one structure, with the defaults documented here and in the
// README. `msstereo process --print-config` prints them as YAML; `--config FILE` loads such a file
// (any subset of keys; an unknown key or a value of the wrong type is an error naming the key).
#pragma once

#include <string>

namespace msstereo {

/// aggregation.method: how the pre-match costs are aggregated before the winners are taken.
enum class AggregationMethod {
  kNone,  ///< "none": the paper's single-pixel costs
  kBox,   ///< "box": a box window of aggregation.box_radius
  kSgm,   ///< "sgm": the box window, then semi-global aggregation
};

/// backend: the compute backend for edges, descriptors and pre-matching (backend.hpp).
enum class BackendKind {
  kCpu,     ///< "cpu": the reference functions
  kOpenCl,  ///< "opencl"
  kVulkan,  ///< "vulkan"
  kAuto,    ///< "auto": the first GPU found, else the CPU (see createBackend)
};

/// The spelling of a choice in YAML, --print-config, report.json, the CLI options and Python.
const char* toString(AggregationMethod method);
const char* toString(BackendKind backend);
/// Parses a spelling (the config loader, the CLI's --backend, Python, the ROS node: the one place
/// each string becomes a value); throws InputError naming the key and listing the choices, e.g.
/// "parameter 'backend' must be one of cpu, opencl, vulkan, auto (got 'cuda')".
void parseChoice(const std::string& text, AggregationMethod& out);
void parseChoice(const std::string& text, BackendKind& out);

/// Sky mask (paper, Algorithm 1): downscale, Gaussian blur, HSV, bluish-grey colours, never in the
/// lower part of the image.
struct SkyConfig {
  bool enabled = true;
  int downscale = 4;        ///< the RGB image is shrunk by this factor first
  double blur_sigma = 1.5;  ///< Gaussian blur on the small image (pixels of the small image)
  int blue_hue_min = 85;    ///< OpenCV hue (0..179) range counted as "bluish"
  int blue_hue_max = 135;
  int blue_saturation_max = 170;  ///< a saturated blue is a blue object, not sky
  int grey_saturation_max = 35;   ///< grey/white sky (overcast)
  int value_min = 130;            ///< sky is bright
  double never_sky_below =
      0.45;                      ///< fraction of the height from the top below which nothing is sky
  bool connected_to_top = true;  ///< keep only sky regions touching the top band (our choice: a
                                 ///< blue car or a white wall lower down is not sky)
  int edge_max =
      40;  ///< pixels within 2 px of a full-resolution edge stronger than this (3x3
           ///< gray max - min) are not sky: keeps rods and posts against the sky; 0 = off
  int texture_max = 8;  ///< sky is smooth in both bands: a pixel whose texture (median of the
                        ///< 3x3 max - min of the small image, gray RGB and NIR; RGB: the least of
                        ///< the four 3x3 windows with the pixel as a corner, NIR: 5x5 centred)
                        ///< exceeds this is not sky; 0 = off. Sensor noise averaged over the
                        ///< downscale block and the sky's gradients stay at 2-6, print, plaster
                        ///< and foliage above it
  double blue_nir_ratio_max = 0.8;  ///< a bluish pixel is sky only where NIR <= this x blue: a
                                    ///< clear sky is dark in the NIR (measured 0.4-0.55), paint
                                    ///< and pigments are not (about 1)
  bool find_gray_card = true;       ///< a uniform dark band across the top (the rig's gray card) is
                                    ///< found in the image and the sky flooded from below it
  double matched_share_max = 0.3;   ///< a superpixel of the sky mask in which more than this share
                                    ///< of pixels matched reliably nearer than infinity is a
                                    ///< surface, not sky (removeMatchedSky); 1 = off
  int matched_min_disparity = 2;    ///< "nearer than infinity": a reliable winner at this disparity
                                    ///< or more (the sky matches at 0, noise at 1)
};

/// enhanceImage: contrast enhancement (CLAHE) and filtering, for both views.
struct EnhanceConfig {
  double clahe_clip = 2.0;
  int clahe_tiles = 8;    ///< tiles per image side
  int median_kernel = 0;  ///< 0 or 1 disables the median filter (off: it
                          ///< erased fine texture the matcher needs)
};

/// Binary descriptors and pre-matching.
struct DescriptorConfig {
  int local_radius = 4;      ///< local descriptor window: (2r+1)^2, comparisons centre-weighted
  double local_sigma = 1.8;  ///< spread of the local sampling pattern (pixels)
  int area_radius = 7;       ///< area descriptor window: wider spread
  double area_sigma = 3.5;
  double local_weight = 0.4;  ///< weight of the local (Laplace) Hamming distance; area gets 1-w
};

/// Cost aggregation before the winner-takes-all used by the superpixel histograms and subpixel
/// stage. Not in the paper (it matches single pixels); a small box keeps single-pixel Hamming noise
/// out of the histograms.
struct AggregationConfig {
  AggregationMethod method = AggregationMethod::kSgm;  ///< none (the paper) | box | sgm
  /// Box window radius for "box" and before "sgm" (with box_edge: the longest arm); 0 = off.
  int box_radius = 4;
  /// > 0: the box becomes a cross-shaped window (aggregateCrossSupport) whose arms, up to
  /// box_radius long, stop before a pixel of the enhanced RGB image differing from the centre by
  /// this much in any channel; 0 = the square box. A cross of 4 / 24 since 2026-12-24 (square box
  /// of radius 2 before): dev suite means 27.5 / 10.2 / 87.8 against 27.6 / 10.6 / 87.2, and the
  /// simulator's thin rods 85.9 against 85.5 on average, where a square box of radius 4 loses
  /// them (README, "Cross-shaped support windows").
  int box_edge = 24;
  /// Semi-global penalty for a disparity change of 1 (0..255 scale), and for any step across an
  /// object border (sgm_p2_edge). 60 since 2026-12-24 (40 before): dev suite means, rounded,
  /// 27.7 / 10.7 / 87.2 against 27.9 / 11.0 / 85.3; the simulator's thin rods 0.2 points lower on
  /// average, -2.1 to +3.2 per scene (README, "P1 60").
  int sgm_p1 = 60;
  int sgm_p2 = 300;  ///< semi-global penalty for larger changes
  /// Semi-global scan lines: 4 (rows and columns) or 8 (and the diagonals). 4 since 2026-12-22:
  /// with today's later stages the diagonals no longer pay (dev suite means 27.8 / 11.0 against
  /// 27.9 / 10.9 % bad-2), and they cross thin upright objects, whose own depth they smooth away
  /// (thin posts 85.3 against 80.9 % within 2 px, rod-hedge 94.6 against 84.3 %); and they are
  /// 6 of the 11 path runs (the banded sums re-run the down paths), so 4 lines take about half the
  /// aggregation's time.
  int sgm_paths = 4;
  int sgm_p2_edge = 48;  ///< > 0: P2 falls to P1 across a step of the enhanced RGB image
                         ///< whose largest channel difference is at least this (an object
                         ///< border), so depth steps follow object edges; 0 = constant P2
};

/// Matcher v2's second matching cost (our addition): a binary descriptor of both views that
/// survives the band change, its Hamming distance blended into the descriptor costs before
/// aggregation. Applies when aggregation.method is not "none" (the paper's single-pixel path
/// keeps its descriptor costs alone).
struct SecondCostConfig {
  bool enabled = true;
  std::string method = "self_similarity";  ///< "self_similarity" (DASC-like, on the enhanced
                                           ///< gray images), "gradient_census" (census of the
                                           ///< Sobel magnitude) or "census" (of the gray images)
  int census_radius_x = 4;                 ///< census window (2*rx+1) x (2*ry+1), <= 64 neighbours
  int census_radius_y = 3;
  int ss_radius = 3;      ///< self-similarity offsets on rings of radius r and 2r
  int ss_box_radius = 2;  ///< self-similarity patch: (2b+1)^2 box
  double weight = 0.5;    ///< share of the second cost in the fused cost, descriptor gets 1-w
  /// Half of the bits of the RGB view's second-cost descriptor (kGrayHalfBits' complement) are
  /// taken of the NIR image a per-frame colour model predicts (fitColourModel, fitted on the
  /// reliable winners of a first pre-match with the gray image's), the other half of the gray
  /// image; where the model is not usable, all of the gray image. The NIR view's are unchanged.
  bool colour_model = true;
  /// With the colour model: pixels where its NIR image is flat beside the gray image
  /// (flatPredictionMask with this ratio, over the self-similarity descriptor's box of radius
  /// ss_radius + ss_box_radius) keep all of the gray image's bits. 0 = off.
  double colour_model_flat_ratio = 0.3;
};

/// Mean-shift superpixels on the downsampled enhanced RGB image.
struct SegmentationConfig {
  int downsample = 2;           ///< image is shrunk by this factor before mean shift
  double spatial_radius = 5.0;  ///< mean-shift spatial window (small-image pixels)
  double color_radius = 10.0;   ///< mean-shift colour window
  double merge_color_distance =
      8.0;                    ///< neighbouring filtered pixels closer than this join one region
  int min_region_pixels = 6;  ///< smaller regions merge into their most similar neighbour
                              ///< (small-image pixels)
};

/// Exclusion zones (paper): gray-card band, border of half the descriptor size, no-overlap band.
struct ExclusionConfig {
  int gray_card_rows = 0;       ///< rows at the top covered by the gray card (0 = none)
  int no_overlap_columns = -1;  ///< width of the band without overlap on the NIR-facing side;
                                ///< -1 = max disparity (the paper) with pixel.enabled false,
                                ///< none with matcher v2 (its left-right check does the job)
};

/// Superpixel disparity from histograms of pixel minima (paper).
struct SuperpixelMatchConfig {
  double minima_tolerance = 0.08;  ///< also keep pixel minima within this fraction of the cost
                                   ///< scale above the pixel's best cost
  int max_minima_per_pixel = 3;
  double cost_tolerance = 0.10;  ///< disparities whose mean cost is within this fraction of the
                                 ///< superpixel's minimum mean cost enter the second histogram
  int histogram_bins = 16;       ///< bins over 0..max disparity
  double min_support = 0.15;     ///< fraction of the superpixel's pixels the winning bin needs
};

/// First refinement: voting among neighbouring superpixels of similar mean hue and variance.
struct RefineVoteConfig {
  int iterations = 2;
  double hue_tolerance = 12.0;       ///< degrees
  double variance_ratio = 3.0;       ///< colour variances within this factor count as similar
  double color_tolerance = 25.0;     ///< mean-colour distance (0..255 BGR) for similarity
  double disparity_tolerance = 1.5;  ///< votes within this many pixels support each other
  double min_agreement = 0.5;        ///< own value kept when its support reaches this share
};

/// Second refinement: clusters bounded by large disparity gradients, flood fill, elimination of
/// small erroneous clusters using similar neighbours.
struct RefineClusterConfig {
  bool enabled = true;
  double gradient_threshold = 3.0;      ///< a disparity step larger than this is a cluster border
  double max_cluster_fraction = 0.004;  ///< clusters smaller than this share of the valid pixels
                                        ///< are candidates for elimination
  bool keep_confident_thin = true;  ///< our fix for the paper's lost thin objects: a small cluster
                                    ///< whose pixels match well is kept
  double confident_cost = 0.25;     ///< "matches well": mean best cost below this fraction of scale
};

/// Matcher v2 (our addition, beyond the paper): every pixel keeps the winner of the aggregated
/// costs where that winner is reliable; the superpixel stage (planes fitted to the reliable
/// pixels) only fills in where it is not. Keeps thin objects (a 3-7 px post has no superpixel of
/// its own) and slanted ground (a superpixel has one plane, not one value).
struct PixelMatchConfig {
  bool enabled = true;          ///< false: the paper's superpixel value for every pixel
  int lr_tolerance = 1;         ///< left-right check: winners of both views within this (px)
  double uniqueness = 0.05;     ///< a pixel keeps its winner when (c2 - c1) / c2 >= this
  double margin_full = 0.3;     ///< margin at which the own winner's confidence reaches 1
  std::string fill = "plane";   ///< unreliable pixels: "plane" (superpixel plane) | "none" (NaN)
  int plane_min_pixels = 12;    ///< reliable pixels a superpixel needs for a plane
  double plane_inlier = 1.0;    ///< RANSAC inlier distance (px)
  int speckle_size = 50;        ///< with fill_holes: regions of fewer pixels (4-connected, steps
                                ///< <= 1 px) are removed and filled from around; 0 = off
  bool fill_holes = true;       ///< pixels still empty after the subpixel stage (the border,
                                ///< planeless holes) take their neighbours' median, confidence
                                ///< at most 0.05 (fillMissingDisparity); sky stays empty
  bool fill_occluded = true;    ///< with fill_holes: a rejected pixel whose match in the other
                                ///< view sees something nearer (occluded there) is emptied and
                                ///< filled from the background side instead of the plane
  int snap_radius = 12;         ///< with fill_holes: depth steps move up to this far (px) onto a
                                ///< stronger colour edge on their nearer side; 0 = off
  bool refine_guesses = true;   ///< with fill_holes: every other guess then takes the median of
                                ///< the reliable disparities within 10 px, weighted by colour
                                ///< likeness (refineGuesses)
  double min_confidence = 0.0;  ///< output: disparities of lower confidence are dropped (NaN);
                                ///< applies to the paper's path too (its superpixel confidence)
};

/// Subpixel disparity: parabola through the pre-match costs around the found disparity.
struct SubpixelConfig {
  int search_radius = 2;  ///< pixel-level search around the superpixel disparity
};

/// NDVI and classification.
struct NdviConfig {
  double threshold = 0.2;    ///< NDVI above this is vegetation
  double min_signal = 0.02;  ///< NIR + RED below this (0..1 scale) gives no NDVI value
};

/// Traversability (host/traversability/, README "Traversability"): ground plane, bird's-eye grid in
/// the ground frame (x right, y up, z forward along the ground, origin below the RGB camera).
struct TraversabilityConfig {
  double cell_size = 0.05;         ///< grid cell side, m
  double range_min = 0.0;          ///< grid from z = range_min ...
  double range_max = 6.0;          ///< ... to z = range_max ahead, m
  double lateral_extent = 3.0;     ///< grid from x = -lateral_extent to +lateral_extent, m
  int min_points = 3;              ///< fewer points in a cell: unknown
  double min_confidence = 0.0;     ///< points with a lower confidence are left out (0 = keep all)
  double free_max_height = 0.05;   ///< free: nothing higher above the ground, m
  double grass_max_height = 0.8;   ///< higher vegetation is vegetation_high (hedges, bushes), m
  double solid_min_height = 0.10;  ///< non-vegetation from this height up may be an obstacle, m
  int solid_min_points = 8;        ///< high non-vegetation points a solid cell needs
  double solid_min_share = 0.5;    ///< non-vegetation share of a solid cell's high points
  double solid_min_column = 0.2;   ///< a supported cell's contiguous non-vegetation column, m
  double ground_tolerance = 0.04;  ///< RANSAC inlier distance, m
  double rig_height_m = 0.0;       ///< prior: camera height above the ground, m (0 = no prior)
  double rig_pitch_deg = 0.0;      ///< prior: downward pitch of the cameras, degrees
  double prior_tolerance_deg = 12.0;  ///< the fitted plane may tilt this far from the prior
  double prior_tolerance_m = 0.2;     ///< and its height differ this much
  std::string vegetation_high_in_map = "occupied";  ///< vegetation_high in traversability.pgm:
                                                    ///< occupied | free | unknown
};

struct Config {
  int max_disparity = 100;  ///< disparities 0..max are searched (paper: 100)
  SkyConfig sky;
  EnhanceConfig enhance;
  DescriptorConfig descriptor;
  SecondCostConfig second_cost;
  AggregationConfig aggregation;
  SegmentationConfig segmentation;
  ExclusionConfig exclusion;
  SuperpixelMatchConfig superpixel;
  RefineVoteConfig refine_vote;
  RefineClusterConfig refine_cluster;
  PixelMatchConfig pixel;
  SubpixelConfig subpixel;
  NdviConfig ndvi;
  TraversabilityConfig traversability;
  BackendKind backend = BackendKind::kCpu;  ///< compute backend for edges, descriptors,
                                            ///< pre-matching: cpu | opencl | vulkan | auto
  std::string device = "0";  ///< device of the backend: index (0 = the first) or part of
                             ///< its name (a non-empty default: YAML reads "" back as null)
  int threads = 0;           ///< worker threads for the CPU stages; 0 = all cores
};

/// Checks ranges; throws InputError naming the parameter ("max_disparity",
/// "descriptor.local_weight").
void validateConfig(const Config& config);

}  // namespace msstereo
