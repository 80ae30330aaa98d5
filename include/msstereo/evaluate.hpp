// Scores of disparity maps and class maps, used by `msstereo eval`, the demo, the tests, the
// comparison tool (msstereo_compare) and the benchmarks. Conventions as in types.hpp: disparity
// CV_32FC1 with NaN = no estimate; ground truth CV_32FC1 with NaN/inf = unknown.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace msstereo {

struct DisparityScores {
  long known = 0;      ///< ground-truth pixels considered (finite GT, mask set if given)
  long estimated = 0;  ///< of those, pixels with an estimate
  double bad05 = 0, bad1 = 0, bad2 = 0, bad4 = 0;  ///< percent of known pixels; missing = bad
  double mean_error = 0;                           ///< mean |d - gt| over estimated known pixels
  double rms_error = 0;
  double density = 0;  ///< percent of known pixels with an estimate
};

/// Scores a CV_32FC1 estimate (NaN = none) against a CV_32FC1 ground truth (NaN/inf = unknown).
/// `mask` (optional CV_8UC1): only pixels where it is non-zero count.
DisparityScores scoreDisparity(const cv::Mat& estimate, const cv::Mat& ground_truth,
                               const cv::Mat& mask = cv::Mat());

/// One point of a sparsification curve: bad-2 (percent, missing = bad) of the `percent` % most
/// confident of the known pixels (`pixels` of them).
struct SparsificationPoint {
  int percent = 0;
  long pixels = 0;
  double bad2 = 0;
};

/// bad-2 of the most confident 10, 20, ..., 100 % of the known ground-truth pixels (mask set if
/// given), ranked by `confidence` (CV_32FC1; pixels without an estimate or confidence last). The
/// 100 % point is scoreDisparity's bad-2. An honest confidence gives a curve that rises with k.
std::vector<SparsificationPoint> sparsificationCurve(const cv::Mat& estimate,
                                                     const cv::Mat& ground_truth,
                                                     const cv::Mat& confidence,
                                                     const cv::Mat& mask = cv::Mat());

/// How readDisparityMap turns file values into pixels of disparity.
struct DisparityFileOptions {
  /// Divisor for integer images (PNG/PGM). 0 = the format's default: 256 for 16-bit PNG (KITTI),
  /// 1 for 8-bit. Middlebury 2001/2003 ground truth: 16 (tsukuba), 8 (venus), 4 (teddy, cones).
  double scale = 0;
  /// Multiply by -1 after reading (float maps that store the disparity negated, the convention of
  /// the CNES Pandora tools for right-to-left maps). Without it a map whose known values are all
  /// negative is rejected with a hint, since a negative disparity is never valid here.
  bool negate = false;
  /// Treat 0 in a float file (PFM, TIFF) as unknown, as Middlebury-derived float ground truths
  /// do (middlebury/cones-lr). Integer files always use 0 = unknown; our own outputs never do,
  /// since 0 is a real disparity (a point at infinity).
  bool zero_is_unknown = false;
};

/// Reads a disparity map or ground truth: PFM (inf = unknown), float32 TIFF (NaN/inf = unknown),
/// 8- or 16-bit one-channel PNG/PGM (0 = unknown, divided by the scale). Returns CV_32FC1 with
/// NaN = unknown. Throws InputError naming `what` and the file for a missing or unreadable file,
/// more than one channel, an unsupported pixel type, or negative values.
cv::Mat readDisparityMap(const std::string& path, const DisparityFileOptions& options,
                         const std::string& what);

/// Non-occluded pixels (CV_8UC1, 255 = visible in both views, 0 = occluded or unknown) from the
/// left- and right-view ground truths of a rectified pair by a left-right consistency check: the
/// left pixel (x, y) with disparity d is visible when the right ground truth at (x - d, y)
/// (nearest pixel) is known and within `tolerance` of d.
cv::Mat nonOccludedFromRightView(const cv::Mat& gt_left, const cv::Mat& gt_right,
                                 double tolerance = 1.0);

/// Colour error map (CV_8UC3 BGR, same size): |d - gt| <= 0.5 dark green, <= 1 green, <= 2
/// yellow, <= 4 orange, > 4 red; known ground truth without an estimate magenta; unknown ground
/// truth (or outside the mask) black. The bands are the bad-N thresholds of scoreDisparity.
cv::Mat renderErrorMap(const cv::Mat& estimate, const cv::Mat& ground_truth,
                       const cv::Mat& mask = cv::Mat());

/// One sparse correspondence: a pixel of the reference view and the same point in the other view.
struct PointMatch {
  cv::Point2d reference, other;
};

/// Reads `x1 y1 x2 y2` lines (blank lines, '#' comments skipped) of a regular file (a FIFO is
/// refused). `first_is_reference`: the first pair is in the reference view (else the second, as in
/// DASC, img1 NIR, img2 RGB). Throws InputError naming the file (and line) for bad input.
std::vector<PointMatch> readPointMatches(const std::string& path, bool first_is_reference);

struct PointScores {
  DisparityScores scores;  ///< the usual scores over the points (known = points inside)
  long outside = 0;        ///< points outside the estimate image (not scored)
  double mean_abs_dy = 0;  ///< mean |y_ref - y_other| of the scored points (rectification)
};

/// Scores an estimate at sparse correspondences. The ground-truth disparity of a match is
/// x_ref - x_other when the reference is the left camera (x_other - x_ref when it is the right);
/// the estimate is read at the reference point rounded to the nearest pixel.
PointScores scorePointMatches(const cv::Mat& estimate, const std::vector<PointMatch>& points,
                              bool reference_is_left);

/// Reads a class map: a one-channel 8-bit image of PixelClass values (0..3), a rendered
/// classes.png as `msstereo process` writes it (colours of renderClasses; the legend strip below
/// is cut off when `expected_size` is given and smaller), or a binary 0/255 vegetation mask
/// (255 = vegetation, 0 = non-vegetation). Throws InputError naming the file for anything else.
cv::Mat readClassMap(const std::string& path, const std::string& what, cv::Size expected_size = {});

struct ClassScores {
  struct PerClass {
    long truth = 0, predicted = 0, both = 0;    ///< pixel counts: label, prediction, intersection
    double iou = 0, precision = 0, recall = 0;  ///< percent
  };
  long labelled = 0;    ///< pixels with a known label (label != kClassUnknown)
  long classified = 0;  ///< of those, pixels with a known prediction
  double accuracy = 0;  ///< percent of labelled pixels predicted as their label
  PerClass vegetation, non_vegetation, sky;
};

/// Per-class IoU, precision and recall of a predicted class map against labels (both CV_8UC1
/// PixelClass, same size) over the labelled pixels; an unknown prediction counts against recall.
ClassScores scoreClasses(const cv::Mat& predicted, const cv::Mat& labels);

}  // namespace msstereo
