// Ground plane by RANSAC on the low points (rows below the principal point, where the ground
// fills most of the view), refitted by least squares on the inliers. The rig prior, when given,
// bounds the planes RANSAC may pick (a hedge face or a panel is never the ground) and stands in
// when the fit fails.
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "msstereo/traversability.hpp"
#include "traversability/ground_projection.hpp"

namespace msstereo {
namespace {

constexpr double kDegree = M_PI / 180.0;
constexpr int kStride = 4;                // every 4th pixel in x and y: 1/16 of the points suffice
constexpr int kIterations = 200;          // P(no all-inlier sample) < 1e-9 at 30 % inliers
constexpr size_t kScoringPoints = 3000;   // hypotheses are scored on an even subset
constexpr double kMaxTiltNoPrior = 45.0;  // without a prior: the ground faces the camera's up

struct Plane {
  cv::Vec3d n;
  double c = 0;  // height of p = n . p + c
};

// Plane through the centroid along the covariance's smallest eigenvector, oriented up.
bool leastSquares(const std::vector<cv::Vec3f>& pts, const std::vector<int>& idx, Plane& out) {
  if (idx.size() < 3) return false;
  cv::Vec3d mean(0, 0, 0);
  for (int i : idx) mean += cv::Vec3d(pts[i]);
  mean /= static_cast<double>(idx.size());
  cv::Matx33d cov = cv::Matx33d::zeros();
  for (int i : idx) {
    const cv::Vec3d d = cv::Vec3d(pts[i]) - mean;
    cov += d * d.t();
  }
  cv::Mat values, vectors;
  cv::eigen(cv::Mat(cov), values, vectors);  // descending eigenvalues
  cv::Vec3d n(vectors.at<double>(2, 0), vectors.at<double>(2, 1), vectors.at<double>(2, 2));
  n /= cv::norm(n);
  double c = -n.dot(mean);
  if (c < 0) n = -n, c = -c;  // the camera (origin) is above the ground
  out = {n, c};
  return true;
}

}  // namespace

GroundPlane fitGroundPlane(const cv::Mat& disparity, const cv::Mat& sky, const cv::Mat& confidence,
                           const StereoGeometry& geometry, const TraversabilityConfig& config) {
  using namespace traversability_detail;
  checkInputs("fitGroundPlane", disparity, nullptr, sky, confidence, geometry);
  const bool has_prior = config.rig_height_m > 0;
  const double pitch = config.rig_pitch_deg * kDegree;
  const cv::Vec3d prior_n(0, -std::cos(pitch), -std::sin(pitch));

  GroundPlane g;
  if (has_prior) {
    g.normal = prior_n;
    g.height_m = config.rig_height_m;
  }
  // Camera-frame points of the lower image half within the grid's range.
  const double f = geometry.focal_px, fb = f * geometry.baseline_m;
  const double cx = geometry.principalX(disparity.cols), cy = geometry.principalY(disparity.rows);
  const double max_depth = 1.5 * config.range_max;
  std::vector<cv::Vec3f> pts;
  for (int v = static_cast<int>(std::ceil(cy)); v < disparity.rows; v += kStride) {
    const float* d = disparity.ptr<float>(v);
    const std::uint8_t* s = sky.empty() ? nullptr : sky.ptr<std::uint8_t>(v);
    const float* q = confidence.empty() ? nullptr : confidence.ptr<float>(v);
    for (int u = 0; u < disparity.cols; u += kStride) {
      if (!usable(d[u], s, q, u, config.min_confidence)) continue;
      const double z = fb / d[u];
      if (z > max_depth) continue;
      pts.emplace_back(static_cast<float>((u - cx) * z / f), static_cast<float>((v - cy) * z / f),
                       static_cast<float>(z));
    }
  }
  g.candidates = static_cast<long>(pts.size());

  const double tol = config.ground_tolerance;
  auto acceptable = [&](const Plane& p) {
    if (has_prior) {
      return p.n.dot(prior_n) >= std::cos(config.prior_tolerance_deg * kDegree) &&
             std::abs(p.c - config.rig_height_m) <= config.prior_tolerance_m;
    }
    return p.n.dot(cv::Vec3d(0, -1, 0)) >= std::cos(kMaxTiltNoPrior * kDegree);
  };
  Plane best;
  long best_score = -1;
  if (pts.size() >= 50) {
    const size_t step = std::max<size_t>(1, pts.size() / kScoringPoints);
    cv::RNG rng(0x6d6f776572ull);  // fixed: the same frame gives the same plane
    const int n = static_cast<int>(pts.size());
    for (int it = 0; it < kIterations; ++it) {
      const int a = rng.uniform(0, n), b = rng.uniform(0, n), c = rng.uniform(0, n);
      if (a == b || b == c || a == c) continue;
      const cv::Vec3d pa(pts[a]), pb(pts[b]), pc(pts[c]);
      cv::Vec3d nn = (pb - pa).cross(pc - pa);
      const double len = cv::norm(nn);
      if (len < 1e-9) continue;
      nn /= len;
      Plane p{nn, -nn.dot(pa)};
      if (p.c < 0) p.n = -p.n, p.c = -p.c;
      if (!acceptable(p)) continue;
      long score = 0;
      for (size_t i = 0; i < pts.size(); i += step)
        score += std::abs(p.n.dot(cv::Vec3d(pts[i])) + p.c) <= tol;
      if (score > best_score) best_score = score, best = p;
    }
  }
  std::vector<int> inliers;
  bool fitted = false;
  if (best_score > 0) {
    Plane p = best;
    for (int round = 0; round < 3; ++round) {
      inliers.clear();
      for (int i = 0; i < static_cast<int>(pts.size()); ++i)
        if (std::abs(p.n.dot(cv::Vec3d(pts[i])) + p.c) <= tol) inliers.push_back(i);
      Plane refit;
      if (!leastSquares(pts, inliers, refit) || !acceptable(refit)) break;
      p = refit;
    }
    inliers.clear();
    double sq = 0;
    for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
      const double r = p.n.dot(cv::Vec3d(pts[i])) + p.c;
      if (std::abs(r) <= tol) inliers.push_back(i), sq += r * r;
    }
    // A plane carried by a handful of points is noise, not the ground.
    if (inliers.size() >= std::max<size_t>(30, pts.size() / 20)) {
      fitted = true;
      g.normal = p.n;
      g.height_m = p.c;
      g.inliers = static_cast<long>(inliers.size());
      g.rms_m = std::sqrt(sq / inliers.size());
      g.method = has_prior ? "ransac+prior" : "ransac";
    }
  }
  if (!fitted) {
    g.from_prior = has_prior;
    g.method = has_prior ? "prior" : "none";
  }
  g.valid = fitted || has_prior;
  g.pitch_deg = std::asin(std::clamp(-g.normal[2], -1.0, 1.0)) / kDegree;
  g.roll_deg = std::asin(std::clamp(g.normal[0], -1.0, 1.0)) / kDegree;
  return g;
}

}  // namespace msstereo
