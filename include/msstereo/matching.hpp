// The matcher of the paper (Algorithm 2), stage by stage. Every stage is one function; the
// pipeline (pipeline.hpp) calls them in order. Conventions in types.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "msstereo/config.hpp"
#include "msstereo/large_buffer.hpp"

namespace msstereo {

// ---- Descriptors -------------------------------------------------------------------------

/// One comparison of a binary descriptor: bit = edge(p + a) > edge(p + b).
struct SamplePair {
  std::int8_t ax, ay, bx, by;
};
using SamplingPattern = std::array<SamplePair, 64>;

/// The fixed local pattern: 64 pairs drawn from an isotropic Gaussian of `sigma` around the
/// centre, clamped to the (2r+1)^2 window, from a fixed-seed generator (so it is the same on every
/// machine and in the kernels); every pair has a != b.
SamplingPattern localPattern(int radius, double sigma);
/// The fixed area pattern: as localPattern, with the wider spread; seeded differently.
SamplingPattern areaPattern(int radius, double sigma);

/// 64-bit descriptor per pixel (CV_64FC1 storage is avoided: a vector, row-major).
struct DescriptorImage {
  int width = 0, height = 0;
  /// On huge pages (10 MB each at 1280x1024): in 4 KB pages the pipeline's 4-6 descriptor
  /// images took 15 000 page faults, 135 ms of Pipeline::prepare on the development VM.
  LargeBuffer<std::uint64_t> bits;
  std::uint64_t at(int x, int y) const { return bits[static_cast<std::size_t>(y) * width + x]; }
};

/// Binary descriptor of a CV_16UC1 edge image with the given pattern; samples outside the image
/// use the nearest border pixel.
/// Writes into `out`, reusing its storage (no allocation when the size is unchanged).
void computeDescriptors(const cv::Mat& edges16, const SamplingPattern& pattern,
                        DescriptorImage& out);
inline DescriptorImage computeDescriptors(const cv::Mat& edges16, const SamplingPattern& pattern) {
  DescriptorImage out;
  computeDescriptors(edges16, pattern, out);
  return out;
}

// ---- Pre-matching ------------------------------------------------------------------------

/// Compact cost volume: uint8 costs, layout [y][x][d] (d fastest), d = 0..max_disparity.
/// 1280x1024 x 101 disparities = 132 MB.
struct CostVolume {
  int width = 0, height = 0, disparities = 0;
  LargeBuffer<std::uint8_t> cost;
  static constexpr int kMaxCost = 255;  ///< also the cost of a disparity outside the NIR image
  const std::uint8_t* at(int x, int y) const {
    return cost.data() + (static_cast<std::size_t>(y) * width + x) * disparities;
  }
  std::uint8_t* at(int x, int y) {
    return cost.data() + (static_cast<std::size_t>(y) * width + x) * disparities;
  }
};

/// Integer weight of the local distance, 0..256 (area gets 256 - w): weight rounded to 1/256.
int quantizedLocalWeight(double local_weight);

/// The combined cost of two Hamming distances (0..64 each), 0..255:
/// (w*local + (256-w)*area) * 255 / 16384, integer arithmetic (bit-exact in every backend).
inline std::uint8_t combinedCost(int local_hamming, int area_hamming, int w) {
  return static_cast<std::uint8_t>(((w * local_hamming + (256 - w) * area_hamming) * 255) / 16384);
}

/// Hamming pre-matching for d = 0..max_disparity of reference (RGB) descriptors against the other
/// view (NIR), whose pixel is at x - d (rgb_is_left) or x + d. Outside the NIR image: kMaxCost.
/// Writes into `out`, reusing its storage (no allocation when the size is unchanged).
void prematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                   const DescriptorImage& other_local, const DescriptorImage& other_area,
                   int max_disparity, double local_weight, bool rgb_is_left, CostVolume& out);
inline CostVolume prematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                                const DescriptorImage& other_local,
                                const DescriptorImage& other_area, int max_disparity,
                                double local_weight, bool rgb_is_left) {
  CostVolume out;
  prematchCosts(ref_local, ref_area, other_local, other_area, max_disparity, local_weight,
                rgb_is_left, out);
  return out;
}

/// Box aggregation of the costs over a (2r+1)^2 window per disparity (mean, rounded down), border
/// pixels averaging over the part of the window inside the image. r = 0 returns a copy; r <= 7.
/// `out` may be `costs` itself: then the volume is filtered in place (a few rows of scratch).
void aggregateCosts(const CostVolume& costs, int radius, CostVolume& out);
inline CostVolume aggregateCosts(const CostVolume& costs, int radius) {
  CostVolume out;
  aggregateCosts(costs, radius, out);
  return out;
}

/// Per pixel, how far its support window reaches left, right, up and down (0..radius each): the
/// arm stops before the first pixel whose largest channel difference to the centre is `edge` or
/// more, so a window never crosses an object border of the guide.
struct CrossArms {
  int width = 0, height = 0, radius = 0;
  std::vector<std::uint8_t> left, right, up, down;  ///< row-major, width * height each
};

/// The arms of every pixel of `guide` (8-bit, 1..4 channels); radius 0..7, edge 1..255.
CrossArms crossArms(const cv::Mat& guide, int radius, int edge);

/// Cross-based aggregation: each pixel's cost becomes, per disparity, the mean (rounded down) over
/// its vertical arm of the row means (rounded down) over each arm pixel's horizontal arm. Wide on
/// plain surfaces, it averages only pixels within `edge` of a pixel within `edge` of the centre,
/// so a rod 3 px wide of its own colour keeps costs of its own. `out` may be `costs` itself
/// (filtered in place, a few rows of scratch).
void aggregateCrossSupport(const CostVolume& costs, const CrossArms& arms, CostVolume& out);
/// The same from the obvious loops: the reference the tests hold aggregateCrossSupport to.
void aggregateCrossSupportReference(const CostVolume& costs, const CrossArms& arms,
                                    CostVolume& out);

/// Parameters of the semi-global aggregation.
struct SemiGlobalParams {
  int p1 = 40;      ///< penalty for a disparity change of 1 (0..255 cost scale)
  int p2 = 300;     ///< penalty for larger changes; 0 <= P1 <= P2 <= 4096
  int paths = 8;    ///< 4 (left, right, down, up) or 8 (and the four diagonals)
  int p2_edge = 0;  ///< with a guide image: the step q -> p costs P1 instead of P2 for any
                    ///< change where g >= p2_edge, g = largest channel difference
                    ///< |guide(p) - guide(q)| (an object border); 0 = constant P2
};

/// Semi-global aggregation, vectorised (16-bit lanes): per path r,
///   L_r(p,d) = C(p,d) + min(L_r(q,d), L_r(q,d+-1) + P1, min_k L_r(q,k) + P2(q,p)) - min_k L_r(q,k)
/// with q = p - r, L_r = C at the first pixel of a path; result min(sum_r L_r / paths, 254) (a
/// shift), kMaxCost kept where the input was kMaxCost. `guide` is CV_8U with 1..4 channels and
/// the volume's size, or empty. `scratch` holds the 16-bit path sums of a band of rows and the
/// checkpoints of the down paths (reused; ~30 MB at 1280x1024 x 101, against 265 MB for the
/// sums of the whole volume). `out` may be `costs` itself (in place: no second volume). Throws
/// std::invalid_argument on bad parameters.
void aggregateSemiGlobal(const CostVolume& costs, const SemiGlobalParams& params,
                         const cv::Mat& guide, CostVolume& out,
                         LargeBuffer<std::uint16_t>& scratch);

/// Elements of aggregateSemiGlobal's scratch for a volume of that size (for callers that allocate
/// it before the first frame); 0 for an empty volume.
std::size_t semiGlobalScratchSize(int width, int height, int disparities, int paths);

/// The same result from the obvious loops (one path at a time, 64-bit sums): the reference the
/// tests hold aggregateSemiGlobal to, bit for bit.
void aggregateSemiGlobalReference(const CostVolume& costs, const SemiGlobalParams& params,
                                  const cv::Mat& guide, CostVolume& out);

/// Semi-global aggregation along four scan lines with penalties P1 (disparity change of 1) and
/// P2 (larger change), on the 0..255 cost scale; the result is the mean over the paths, 0..254,
/// with kMaxCost kept where the input was kMaxCost (outside the NIR image). 0 <= P1 <= P2 <= 4096.
/// `scratch`: as above (reused between calls).
void aggregateSemiGlobal(const CostVolume& costs, int p1, int p2, CostVolume& out,
                         LargeBuffer<std::uint16_t>& scratch);
inline CostVolume aggregateSemiGlobal(const CostVolume& costs, int p1, int p2) {
  CostVolume out;
  LargeBuffer<std::uint16_t> scratch;
  aggregateSemiGlobal(costs, p1, p2, out, scratch);
  return out;
}

// ---- Second matching cost (matcher v2) --------------------------------------------------

/// Neighbours of a (2*radius_x+1) x (2*radius_y+1) census window: its bits per pixel.
int censusBits(int radius_x, int radius_y);

/// Census transform of a CV_8UC1 or CV_16UC1 image: bit i (neighbours in row-major order of the
/// window, the centre skipped) = image(p + offset_i) < image(p); neighbours outside the image
/// are the nearest border pixel. Invariant to any strictly increasing remap of the intensities.
/// The window needs 1..64 neighbours (censusBits); throws std::invalid_argument otherwise.
/// Writes into `out`, reusing its storage.
void censusTransform(const cv::Mat& image, int radius_x, int radius_y, DescriptorImage& out);

/// |Sobel x| + |Sobel y| (3x3, replicated border) of a CV_8UC1 image, CV_16UC1. The same for an
/// image and its inverse (255 - image), so a census of it survives a contrast inversion.
cv::Mat gradientMagnitude(const cv::Mat& gray8);

/// The 16 offsets of selfSimilarityDescriptors: two rings of 8 directions, radius r (even k)
/// and 2r (odd k, turned by 22.5 degrees), alternating.
std::array<cv::Point, 16> selfSimilarityOffsets(int radius);

/// 64-bit self-similarity descriptor of a CV_8UC1 image (in the spirit of DASC): with
/// S_k(p) = sum over the (2*box_radius+1)^2 box around p of |I(q) - I(q + o_k)| for the 16
/// offsets o_k of selfSimilarityOffsets(radius), bit 4k + j (j = 0..3) = S_k < S_((k+j+1) mod 16).
/// Every pixel outside the image (of the box or at q + o_k) is the nearest border pixel.
/// The same for an image and its inverse; radius 1..16, box_radius 0..3 (else
/// std::invalid_argument). Writes into `out`, reusing its storage.
void selfSimilarityDescriptors(const cv::Mat& gray8, int radius, int box_radius,
                               DescriptorImage& out);

/// out = (from_mask & mask) | (rest & ~mask) per pixel: the bits of `mask` from one descriptor
/// image, the others from the second; where `whole` (CV_8UC1 of the images' size, or empty =
/// nowhere) is non-zero, all bits from `from_mask`. `out` may be either input. Rows in parallel;
/// throws std::invalid_argument when the sizes differ.
void mergeDescriptorBits(const DescriptorImage& from_mask, const DescriptorImage& rest,
                         std::uint64_t mask, DescriptorImage& out,
                         const cv::Mat& whole = cv::Mat());

/// CV_8UC1, 255 where the colour model's NIR image `predicted8` is flat beside the gray image
/// `gray8` (both CV_8UC1, one size): its local standard deviation over a (2 radius + 1)^2 box,
/// divided by its median over the image, is below `ratio` times the gray image's, divided by
/// its. There the model has most likely missed a material (a thin rod of a colour it was not
/// fitted on, a metamer) and the pipeline keeps the gray image's bits alone. ratio 0: nowhere.
/// Throws std::invalid_argument for other types or sizes, radius < 1, a negative or non-finite
/// ratio.
cv::Mat flatPredictionMask(const cv::Mat& predicted8, const cv::Mat& gray8, int radius,
                           double ratio);

/// The bits the gray image keeps in the RGB view's second descriptor when the colour model is
/// used: comparisons j = 0, 1 of each offset k of selfSimilarityDescriptors (bits 4k, 4k + 1);
/// j = 2, 3 come from the colour model's NIR image. Half of the comparisons each: the same
/// weight for the two images.
constexpr std::uint64_t kGrayHalfBits = 0x3333333333333333ull;

/// Fixed-point factors of the blend of a second binary cost into the descriptor costs.
struct BinaryCostBlend {
  std::uint32_t descriptor_factor = 0;  ///< (256 - W) * 256, W = round(weight * 256)
  std::uint32_t second_factor = 0;      ///< round(W * 255 * 256 / bits)
};
BinaryCostBlend binaryCostBlend(double weight, int bits);

/// One fused cost: min(254, (descriptor_factor * c + second_factor * h + 2^15) >> 16), i.e. the
/// blend (1 - w) * c + w * (h * 255 / bits) rounded, kept below kMaxCost.
inline std::uint8_t fusedBinaryCost(std::uint32_t c, std::uint32_t h, const BinaryCostBlend& b) {
  const std::uint32_t v = (b.descriptor_factor * c + b.second_factor * h + 32768u) >> 16;
  return static_cast<std::uint8_t>(v < 254u ? v : 254u);
}

/// Fuses the Hamming distance h of two binary descriptor images (reference view and other view,
/// `bits` meaningful bits each: census or self-similarity) into the descriptor cost volume in
/// place, for every disparity whose match lies inside the other image (x - d for rgb_is_left,
/// x + d otherwise): c = fusedBinaryCost(c, h, binaryCostBlend(weight, bits)). Disparities outside
/// keep kMaxCost. Rows in parallel. Throws std::invalid_argument when the sizes differ.
void fuseBinaryCosts(const DescriptorImage& ref, const DescriptorImage& other, int bits,
                     double weight, bool rgb_is_left, CostVolume& costs);

/// Matcher v2's pre-matching in one pass over the volume: bit for bit
///   prematchCosts(ref_local, ref_area, other_local, other_area, max_disparity, local_weight,
///                 rgb_is_left, out);
///   fuseBinaryCosts(ref_second, other_second, second_bits, second_weight, rgb_is_left, out);
/// with every cost computed and blended once. Rows in parallel; `out` is resized only when its
/// size changes. row_step > 1 computes rows 0, row_step, 2 row_step, ... only and leaves the
/// others as they were (for a reader of those rows alone: sampleMatchedColours reads every
/// kColourSampleStride-th row). Throws std::invalid_argument when the six images differ in size,
/// for max_disparity < 0, second_bits outside 1..64 or row_step < 1.
void fusedPrematchCosts(const DescriptorImage& ref_local, const DescriptorImage& ref_area,
                        const DescriptorImage& other_local, const DescriptorImage& other_area,
                        const DescriptorImage& ref_second, const DescriptorImage& other_second,
                        int second_bits, double second_weight, int max_disparity,
                        double local_weight, bool rgb_is_left, CostVolume& out, int row_step = 1);

// ---- Colour model of the NIR band (matcher v2) -------------------------------------------

/// A per-frame model of the NIR view from the RGB view's colour (our addition): NIR / 255 ~
/// sum_k weights[k] * f_k(r, g, b), with r, g, b the channels / 255 and f the ten monomials of
/// degree <= 2: 1, r, g, b, r^2, g^2, b^2, rg, rb, gb. Which colours are bright in NIR depends on
/// the materials and the light of each scene (leaves are bright, most paints dark), so it is
/// fitted anew on every frame from pixels that already match reliably.
struct ColourToNirModel {
  static constexpr int kTerms = 10;
  /// Fewer matched pairs than this, or r2 below kMinR2, and the model is not used.
  static constexpr int kMinSamples = 1000;
  /// The model must explain at least a quarter of the NIR variance of its inliers: a weaker one
  /// predicts a flat, low-contrast image whose structure is no longer the scene's.
  static constexpr double kMinR2 = 0.25;
  std::array<double, kTerms> weights{};
  int samples = 0;      ///< matched (colour, NIR) pairs offered to the fit
  int inliers = 0;      ///< pairs left after the last trimming round
  double r2 = 0;        ///< 1 - residual / total NIR variance, over the inliers
  bool usable = false;  ///< samples >= kMinSamples, r2 >= kMinR2 and finite weights
};

/// One matched pair: the reference pixel's colour (8-bit B, G, R) and the NIR value it matches.
struct ColourSample {
  std::uint8_t b = 0, g = 0, r = 0, nir = 0;
};

/// The least-squares ColourToNirModel of `samples`, refitted on its inliers: pairs whose residual
/// is within 2.5 robust standard deviations (1.4826 x the median absolute residual over all
/// pairs), until their number settles (at most 8 fits). Holds against any share of wrong pairs
/// below half. Collinear colours (a gray image) give the least-norm solution. Never throws; an
/// empty or degenerate set gives usable = false.
ColourToNirModel fitColourModel(const std::vector<ColourSample>& samples);

/// The rows and columns sampleMatchedColours samples: every kColourSampleStride-th.
constexpr int kColourSampleStride = 4;

/// The pairs fitColourModel learns from: every fourth pixel of every fourth row of the
/// reference view (kColourSampleStride; no other row of `costs` is read), outside `skip` (CV_8UC1,
/// 255 = skip, e.g. sky; empty = none), whose winner in `costs` is reliable as for the sky test
/// (margin >= uniqueness, left-right check within lr_tolerance; pre-match or box costs, not
/// semi-global ones), paired with the NIR pixel it matches. rgb8: CV_8UC3 BGR, nir8: CV_8UC1, both
/// of the volume's size (else std::invalid_argument). Rows in parallel; the pairs are in row-major
/// order.
std::vector<ColourSample> sampleMatchedColours(const cv::Mat& rgb8, const cv::Mat& nir8,
                                               const CostVolume& costs, const cv::Mat& skip,
                                               bool rgb_is_left, double uniqueness,
                                               int lr_tolerance);

/// The NIR image `model` predicts from a CV_8UC3 BGR image: CV_8UC1, 255 * the model's value,
/// rounded and clamped to 0..255. Rows in parallel.
cv::Mat predictNirFromColour(const cv::Mat& rgb8, const ColourToNirModel& model);

// ---- Superpixels -------------------------------------------------------------------------

/// Labels CV_32SC1 (0..count-1) at full resolution.
struct Superpixels {
  cv::Mat labels;
  int count = 0;
};

/// cv::pyrMeanShiftFiltering(src, dst, spatial_radius, color_radius, max_level) with its default
/// termination (5 iterations or a step <= 1), bit for bit, but parallel over rows and vectorised.
/// src CV_8UC3; dst is allocated anew (it may not alias src).
void meanShiftFilter(const cv::Mat& src, cv::Mat& dst, double spatial_radius, double color_radius,
                     int max_level);

/// Mean-shift filtering of the downsampled enhanced RGB image, regions of similar filtered colour
/// grown by flood fill, tiny regions merged, labels upsampled (nearest) to the full size.
Superpixels meanShiftSuperpixels(const cv::Mat& enhanced_rgb8, const SegmentationConfig& config);

/// Statistics per superpixel (computed on the rectified RGB image).
struct SuperpixelStats {
  std::vector<int> pixel_count;
  std::vector<cv::Vec3f> mean_bgr;
  std::vector<float> color_variance;         ///< mean of the three channel variances
  std::vector<float> mean_hue;               ///< degrees 0..360, circular mean
  std::vector<float> hue_concentration;      ///< 0..1 (1 = all pixels the same hue)
  std::vector<std::vector<int>> neighbours;  ///< 4-adjacent labels, sorted, unique
};
SuperpixelStats computeSuperpixelStats(const Superpixels& superpixels, const cv::Mat& rgb8);

// ---- Exclusion zones ---------------------------------------------------------------------

/// CV_8UC1 mask, 255 = excluded: the top `gray_card_rows`, a border of `border` pixels, and the
/// no-overlap band on the NIR-facing side (left when RGB is the left camera).
cv::Mat exclusionMask(cv::Size size, int gray_card_rows, int border, int no_overlap_columns,
                      bool rgb_is_left);

// ---- Superpixel disparity and refinement -------------------------------------------------

/// Disparity (NaN = none) and a confidence in [0,1] per superpixel.
struct SuperpixelDisparity {
  std::vector<float> disparity;
  std::vector<float> confidence;
  std::vector<float> best_cost;  ///< mean best pixel cost (0..255) of the superpixel
};

/// Histogram matching per superpixel (paper): pixel minima of the costs (with the near minima),
/// per-disparity counts and mean costs, then the winning bin's mean disparity. Pixels that are
/// excluded or sky do not vote. `winners` (optional): pixelWinners(costs, ...).disparity, whose
/// costs are the pixels' least costs, read there instead of searched (the same result, faster).
SuperpixelDisparity superpixelDisparity(const CostVolume& costs, const Superpixels& superpixels,
                                        const cv::Mat& invalid_mask,
                                        const SuperpixelMatchConfig& config,
                                        const cv::Mat& winners = cv::Mat());

/// First refinement: each superpixel is compared with its similar neighbours and takes the value
/// that most of them (weighted by pixel count and confidence) support.
SuperpixelDisparity refineByVoting(const SuperpixelDisparity& input, const SuperpixelStats& stats,
                                   const RefineVoteConfig& config);

/// Paints superpixel disparities into a CV_32FC1 map (NaN where none or invalid_mask != 0).
cv::Mat paintSuperpixelDisparity(const SuperpixelDisparity& sp, const Superpixels& superpixels,
                                 const cv::Mat& invalid_mask);

/// Second refinement: clusters of superpixels without large internal disparity steps (flood fill
/// across steps <= gradient_threshold); small clusters are eliminated (take the value of the most
/// similar neighbouring superpixel outside the cluster, or none), unless they match confidently.
SuperpixelDisparity refineClusters(const SuperpixelDisparity& input, const SuperpixelStats& stats,
                                   const RefineClusterConfig& config);

// ---- Per-pixel matching (matcher v2) -----------------------------------------------------

/// Winner-takes-all of a cost volume in both views. The other (NIR) view's winners come from the
/// same volume read diagonally: the NIR pixel xo at disparity d is the reference pixel xo + d
/// (rgb_is_left) or xo - d, so no second volume is built.
struct PixelWinners {
  cv::Mat disparity;        ///< CV_16SC1 reference-view winner (first of equal costs); -1 = none
  cv::Mat margin;           ///< CV_32FC1 uniqueness (c2 - c1) / max(c2, 1) in [0, 1], where c1
                            ///< is the winner's cost and c2 the least cost more than 1 px away
  cv::Mat other_disparity;  ///< CV_16SC1 winner of each pixel of the other view; -1 = none
};
PixelWinners pixelWinners(const CostVolume& costs, bool rgb_is_left);
/// pixelWinners of the image rows 0, row_step, 2 row_step, ... only (row r of each map is image
/// row r * row_step; no other row of `costs` is read): for a stage that samples rows.
PixelWinners pixelWinnersOfRows(const CostVolume& costs, bool rgb_is_left, int row_step);

/// CV_8UC1, 255 where the reference winner passes the left-right check: the other view's winner
/// at the matched pixel is within `tolerance` px of it. 0 where it fails or there is no winner.
cv::Mat leftRightConsistent(const PixelWinners& winners, bool rgb_is_left, int tolerance);

/// The sky mask `sky` (CV_8UC1, 255 = sky) less every superpixel in which more than
/// config.matched_share_max of its sky pixels match reliably at config.matched_min_disparity or
/// more: winner of `costs` with margin >= `uniqueness` (as pixelWinners) that passes the
/// left-right check within `lr_tolerance`. The sky is at infinity; a region that matches nearer
/// is a surface. Also less every superpixel most of whose sky pixels are set in `nir_textured`
/// (computeSkyMask's NIR texture; empty = none): the sky is smooth in both bands. `costs`: the
/// local costs (pre-match or box), not the semi-global ones, which carry a neighbour's disparity
/// into plain regions. Tests every second pixel of every second row. Returns a new mask;
/// matched_share_max >= 1 returns a copy.
cv::Mat removeMatchedSky(const cv::Mat& sky, const cv::Mat& nir_textured,
                         const Superpixels& superpixels, const CostVolume& costs, bool rgb_is_left,
                         const SkyConfig& config, double uniqueness, int lr_tolerance);

/// The matcher v2 result before the subpixel stage.
struct FusedDisparity {
  cv::Mat disparity;   ///< CV_32FC1 coarse disparity, NaN = none
  cv::Mat confidence;  ///< CV_32FC1 in [0, 1], NaN where disparity is NaN (see fuseDisparity)
  cv::Mat own;         ///< CV_8UC1, 255 where the pixel kept its own winner
};

/// Per pixel: the pixel's own winner where it is reliable (left-right consistent and margin >=
/// config.uniqueness); elsewhere (config.fill == "plane") the plane fitted robustly (RANSAC on
/// the reliable pixels, least squares on the inliers) to the superpixel's reliable pixels, or the
/// superpixel's own value `fallback` (CV_32FC1, NaN = none) where no plane could be fitted.
/// Confidence, higher = more likely right (sorted by it, the bad-pixel share falls):
///  - own winner:       0.5 + 0.5 * min(1, margin / config.margin_full)
///  - superpixel plane: 0.5 * inlier share of the plane * sqrt(share of reliable pixels in the
///                      superpixel), so a plane carried by few or scattered pixels ranks low
///  - fallback value:   0.1 * the superpixel's histogram confidence
/// invalid_mask != 0 (excluded, sky) gives NaN.
FusedDisparity fuseDisparity(const PixelWinners& winners, const cv::Mat& consistent,
                             const Superpixels& superpixels, const SuperpixelDisparity& fallback,
                             const cv::Mat& invalid_mask, const PixelMatchConfig& config);

/// Fills pixels without a disparity (NaN) where fillable != 0 (CV_8UC1; 0 = must stay empty:
/// sky, gray card) with the median of the nearest disparities met along the 8 directions (a walk
/// stops at a pixel that must stay empty or at the image edge); pixels that meet none stay NaN.
/// Where background != 0 (CV_8UC1, or empty = nowhere: occluded pixels) the second lowest of
/// them instead, the farther surface. A filled pixel's confidence is max_confidence * (directions
/// within 1 px of the chosen value) / 8 (README "Matcher v2").
void fillMissingDisparity(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& fillable,
                          const cv::Mat& background, float max_confidence);

/// A second opinion on the guesses fillMissingDisparity leaves (a pixel with a disparity and a
/// confidence below max_confidence; one that all 8 lines agreed on has max_confidence and is
/// kept). Each takes the weighted median of the reliable disparities (confidence >=
/// reliable_confidence) at every second pixel within +-10 px (at even offsets), each weighted by
/// exp(-(|dB| + |dG| + |dR|) / 20) of its colour in `bgr` (CV_8UC3, the reference view) against
/// the guess's, in 1 px bins up to max_disparity + 1 (the first bin where the running weight
/// reaches half the total). The new confidence is max_confidence times the weight share within
/// 1 px of the median. A guess with no reliable pixel of a similar colour around it keeps its
/// value (README "Matcher v2").
void refineGuesses(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& bgr, int max_disparity,
                   float reliable_confidence, float max_confidence);

/// The band of `band` columns at the NIR-facing edge (RGB left: the left edge): a pixel there
/// may match outside the NIR image, where the cost volume knows nothing. Per row, the pixels of
/// the band before the row's first anchor (a reliable pixel: confidence >= reliable_confidence,
/// its match inside the image: x >= d with RGB left, x + d < width with RGB right, and of the 16
/// pixels from it towards the interior at least 8 reliable, 80 % of those within 1 px of its
/// disparity: a lone reliable pixel in the band is often a chance match) that have a disparity
/// below that confidence, and where fillable != 0 (CV_8UC1, or empty = everywhere), take that
/// pixel's disparity and the confidence max_confidence (a guess; README "Matcher v2"). Rows
/// without such a pixel are left as they are.
void extendEdgeBand(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& fillable,
                    bool rgb_is_left, int band, float reliable_confidence, float max_confidence);

/// Depth edges moved onto colour edges (matcher v2, against the nearer surface's fattening):
/// for each step of more than 2 px between neighbours of a row, the strongest colour edge of `bgr`
/// (CV_8UC3, the reference view; |dB| + |dG| + |dR|) within `radius` px on the step's nearer
/// side, if it is stronger than the step's own edge and than 24 levels, if the nearer surface
/// goes on for at least max(radius, 2) px beyond it (a thin object keeps every pixel), and if the
/// pixels between it and the step look more like the far side than like the near side beyond the
/// edge: those pixels take the far side's disparity and the confidence guess_confidence. Steps are
/// found in the map as it was before the call; rows only (README "Depth edges onto colour
/// edges"). radius 0 = off. Returns the number of pixels moved.
int snapDepthEdges(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& bgr, int radius,
                   float guess_confidence);

/// The last step of the disparity (runPipeline): a NaN confidence (a subpixel value without one)
/// becomes 0, the lowest; then disparity and confidence become NaN together where the disparity is
/// not finite or the confidence is below `min_confidence` (DESIGN.md: confidence is NaN exactly
/// where there is no disparity), so every later stage (NDVI, clouds) drops the point. Both
/// CV_32FC1 of one size.
void dropUnconfident(cv::Mat& disparity, cv::Mat& confidence, float min_confidence);

/// CV_8UC1, 255 where the reference winner's match in the other view has a winner larger than
/// it by more than `tolerance` px: that view sees something nearer there, so the reference pixel
/// is likely occluded in it (the left-right check's occlusion case, not a mismatch).
cv::Mat occludedInOtherView(const PixelWinners& winners, bool rgb_is_left, int tolerance);

/// Removes (sets disparity and confidence to NaN) every 4-connected region of finite disparities
/// whose neighbours step by at most max_step px and that has fewer than max_size pixels: small
/// islands unlike their surroundings are wrong matches far more often than small objects.
/// Returns the number of pixels removed.
int removeSpeckles(cv::Mat& disparity, cv::Mat& confidence, int max_size, float max_step);

// ---- Subpixel ----------------------------------------------------------------------------

/// The integer half of subpixelDisparity, which the compute backends also run: per pixel of a
/// CV_32FC1 coarse map, the disparity `best` of least cost within +-radius of the coarse value
/// (rounded half away from zero, then clamped to 0..D-1; the first of equal costs wins) and the
/// costs at best-1, best and best+1. Out: CV_16SC4 (best, c_minus, c0, c_plus); best = -1 where the
/// coarse value is not finite; c_minus / c_plus = kMaxCost where best-1 / best+1 is outside 0..D-1.
void parabolaInputs(const cv::Mat& coarse_disparity, const CostVolume& costs, int radius,
                    cv::Mat& out);

/// The float half: best + parabolaOffset(c_minus, c0, c_plus), without the offset at the ends of
/// 0..D-1 (D = disparities); NaN where best = -1 or c0 = kMaxCost (the match would lie outside
/// the NIR image).
cv::Mat subpixelFromParabola(const cv::Mat& parabola_inputs, int disparities);

/// Per pixel: the best cost within +-radius of the coarse disparity, refined by the parabola
/// through it and its two neighbours (offset clamped to +-0.5). NaN stays NaN. Equal to
/// subpixelFromParabola(parabolaInputs(...)).
cv::Mat subpixelDisparity(const cv::Mat& coarse_disparity, const CostVolume& costs, int radius);

/// Parabola vertex offset in [-0.5, 0.5] through (−1,c_minus), (0,c0), (1,c_plus).
float parabolaOffset(float c_minus, float c0, float c_plus);

}  // namespace msstereo
