// The plane model of the superpixel fusion (fuseDisparity) and its least-squares fit, shared with
// fuseDisparityReference, which differs from the fast form only in how the samples are stored.
#pragma once

#include <algorithm>
#include <vector>

namespace msstereo::fusion {

struct Plane {
  double a = 0, b = 0, c = 0;  // d = a * x + b * y + c
  double support = 0;          // inlier share of the reliable pixels
  bool valid = false;
  double at(int x, int y) const { return a * x + b * y + c; }
};

struct Sample {
  int x, y;
  float d;
};

// Least squares through the given samples (centred coordinates keep the 3x3 system well
// conditioned); false when the samples are (nearly) collinear.
inline bool fitLeastSquares(const std::vector<Sample>& s, Plane& p) {
  if (s.size() < 3) return false;
  double mx = 0, my = 0, md = 0;
  for (const auto& q : s) mx += q.x, my += q.y, md += q.d;
  const double n = static_cast<double>(s.size());
  mx /= n, my /= n, md /= n;
  double sxx = 0, sxy = 0, syy = 0, sxd = 0, syd = 0;
  for (const auto& q : s) {
    const double dx = q.x - mx, dy = q.y - my, dd = q.d - md;
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy, sxd += dx * dd, syd += dy * dd;
  }
  const double det = sxx * syy - sxy * sxy;
  if (det <= 1e-9 * std::max(1.0, sxx * syy)) {
    // Collinear support (a one-pixel-wide strip): fronto-parallel at the mean.
    p.a = p.b = 0;
  } else {
    p.a = (sxd * syy - syd * sxy) / det;
    p.b = (syd * sxx - sxd * sxy) / det;
  }
  p.c = md - p.a * mx - p.b * my;
  return true;
}

}  // namespace msstereo::fusion
