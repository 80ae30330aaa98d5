// fitColourModel as first written (kept here, unchanged in its arithmetic, as the reference of
// the parity test): the monomials recomputed per pass, scalar sums.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo::test {

namespace colour_reference {

using Terms = std::array<double, ColourToNirModel::kTerms>;

inline Terms terms(const ColourSample& s) {
  const double r = s.r / 255.0, g = s.g / 255.0, b = s.b / 255.0;
  return {1.0, r, g, b, r * r, g * g, b * b, r * g, r * b, g * b};
}

inline double predict(const Terms& f, const Terms& w) {
  double v = 0;
  for (int k = 0; k < ColourToNirModel::kTerms; ++k) v += f[k] * w[k];
  return v;
}

inline bool solve(const std::vector<ColourSample>& samples, const std::vector<char>& use,
                  Terms& w) {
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
  if (!cv::solve(ata, aty, x, cv::DECOMP_SVD)) return false;
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(x(k))) return false;
    w[k] = x(k);
  }
  return true;
}

}  // namespace colour_reference

inline ColourToNirModel referenceFitColourModel(const std::vector<ColourSample>& samples) {
  using namespace colour_reference;
  ColourToNirModel model;
  model.samples = static_cast<int>(samples.size());
  if (samples.empty()) return model;
  std::vector<char> use(samples.size(), 1);
  std::vector<double> residual(samples.size()), magnitude(samples.size());
  Terms w{};
  int previous = -1;
  for (int round = 0; round < 8; ++round) {
    if (!solve(samples, use, w)) return model;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      residual[i] = samples[i].nir / 255.0 - predict(terms(samples[i]), w);
      magnitude[i] = std::abs(residual[i]);
    }
    const std::size_t mid = magnitude.size() / 2;
    std::nth_element(magnitude.begin(), magnitude.begin() + mid, magnitude.end());
    const double limit = 2.5 * 1.4826 * magnitude[mid];
    int count = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      use[i] = std::abs(residual[i]) <= limit;
      count += use[i];
    }
    model.inliers = count;
    if (count == previous) break;
    previous = count;
  }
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

}  // namespace msstereo::test
