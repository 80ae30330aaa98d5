// The per-frame colour model of the NIR band: a least-squares fit of NIR on the ten monomials of
// degree <= 2 of the colour, refitted on its inliers. The pairs come from the winners of the
// pre-match costs, of which a third or more can be wrong on a cross-spectral pair; a wrong match
// pairs a colour with an unrelated NIR value, far from the model the right matches agree on. The
// inlier band is 2.5 robust standard deviations (1.4826 x the median absolute residual over all
// pairs), which, unlike the residuals' own deviation, the wrong pairs cannot widen while they
// are fewer than half.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

constexpr int kMaxRounds = 8;  // refits; the inlier set is stable after 3-5 on real pairs
constexpr double kTrim = 2.5;  // robust standard deviations

using Terms = std::array<double, ColourToNirModel::kTerms>;

Terms terms(const ColourSample& s) {
  const double r = s.r / 255.0, g = s.g / 255.0, b = s.b / 255.0;
  return {1.0, r, g, b, r * r, g * g, b * b, r * g, r * b, g * b};
}

double predict(const Terms& f, const Terms& w) {
  double v = 0;
  for (int k = 0; k < ColourToNirModel::kTerms; ++k) v += f[k] * w[k];
  return v;
}

// Least squares over the samples flagged in `use`; false when there are too few or the solution
// is not finite.
bool solve(const std::vector<ColourSample>& samples, const std::vector<char>& use, Terms& w) {
  constexpr int n = ColourToNirModel::kTerms;
  cv::Matx<double, n, n> ata = cv::Matx<double, n, n>::zeros();
  cv::Matx<double, n, 1> aty = cv::Matx<double, n, 1>::zeros();
  int count = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!use[i]) continue;
    const Terms f = terms(samples[i]);
    const double y = samples[i].nir / 255.0;
    for (int a = 0; a < n; ++a) {
      aty(a) += f[a] * y;
      for (int b = a; b < n; ++b) ata(a, b) += f[a] * f[b];
    }
    ++count;
  }
  if (count < n) return false;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < a; ++b) ata(a, b) = ata(b, a);
  cv::Matx<double, n, 1> x = cv::Matx<double, n, 1>::zeros();
  // SVD: a gray image (r = g = b) makes the monomials collinear; this gives the least-norm fit.
  if (!cv::solve(ata, aty, x, cv::DECOMP_SVD)) return false;
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(x(k))) return false;
    w[k] = x(k);
  }
  return true;
}

}  // namespace

ColourToNirModel fitColourModel(const std::vector<ColourSample>& samples) {
  ColourToNirModel model;
  model.samples = static_cast<int>(samples.size());
  if (samples.empty()) return model;
  std::vector<char> use(samples.size(), 1);
  std::vector<double> residual(samples.size()), magnitude(samples.size());
  Terms w{};
  int previous = -1;
  for (int round = 0; round < kMaxRounds; ++round) {
    if (!solve(samples, use, w)) return model;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      residual[i] = samples[i].nir / 255.0 - predict(terms(samples[i]), w);
      magnitude[i] = std::abs(residual[i]);
    }
    const std::size_t mid = magnitude.size() / 2;
    std::nth_element(magnitude.begin(), magnitude.begin() + mid, magnitude.end());
    const double limit = kTrim * 1.4826 * magnitude[mid];
    int count = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      use[i] = std::abs(residual[i]) <= limit;
      count += use[i];
    }
    model.inliers = count;
    if (count == previous) break;  // settled
    previous = count;
  }
  // Over the inliers: the wrong pairs say how good the matches are, not the model.
  double mean = 0;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (use[i]) mean += samples[i].nir / 255.0;
  mean /= std::max(model.inliers, 1);
  double total = 0, left = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!use[i]) continue;
    const double dy = samples[i].nir / 255.0 - mean;
    total += dy * dy;
    left += residual[i] * residual[i];
  }
  model.weights = w;
  model.r2 = total > 0 ? 1.0 - left / total : 0.0;
  model.usable =
      model.samples >= ColourToNirModel::kMinSamples && model.r2 >= ColourToNirModel::kMinR2;
  return model;
}

}  // namespace msstereo
