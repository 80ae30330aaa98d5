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
#include <cstring>
#include <vector>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

constexpr int kMaxRounds = 8;  // refits; the inlier set is stable after 3-5 on real pairs
constexpr double kTrim = 2.5;  // robust standard deviations
constexpr int kTerms = ColourToNirModel::kTerms;

// Every pair's ten monomials and its NIR target (all / 255), computed once for all the refits
// instead of per pass and pair (32 625 pairs, as the 1280x1024 vineyard frame gives, up to 8
// passes, single-threaded: 5.9 -> 2.8 ms on the development VM):
// - `rows`: per pair the terms, then the target, then zeros, 16 values (two vectors of 8);
// - `columns`: term k of every pair at k * n, so the prediction runs over 8 pairs at once.
// Every sum below is taken in the pairs' order with the products of the first version (one
// term per pair and accumulator), so the vectors give the same bits as scalar loops wherever the
// compiler fuses the same multiply-adds in both (the optimised x86-64 build: the parity test).
typedef double v8d __attribute__((vector_size(64)));
constexpr int kRowValues = 16;

struct Design {
  std::size_t n = 0;
  std::vector<double> rows, columns, target;
  explicit Design(const std::vector<ColourSample>& samples)
      : n(samples.size()), rows(n * kRowValues, 0.0), columns(n * kTerms), target(n) {
    for (std::size_t i = 0; i < n; ++i) {
      const ColourSample& s = samples[i];
      const double r = s.r / 255.0, g = s.g / 255.0, b = s.b / 255.0;
      const double f[kTerms] = {1.0, r, g, b, r * r, g * g, b * b, r * g, r * b, g * b};
      double* row = &rows[i * kRowValues];
      for (int k = 0; k < kTerms; ++k) {
        row[k] = f[k];
        columns[k * n + i] = f[k];
      }
      target[i] = row[kTerms] = s.nir / 255.0;
    }
  }
};

// Least squares over the pairs flagged in `use`; false when there are too few or the solution
// is not finite. Row a of the normal equations (and a's entry of A^T y, lane kTerms) is one
// pair of vector accumulators, each lane summed over the pairs in order.
bool solve(const Design& design, const std::vector<char>& use, std::array<double, kTerms>& w) {
  v8d acc[kTerms][2] = {};
  int count = 0;
  for (std::size_t i = 0; i < design.n; ++i) {
    if (!use[i]) continue;
    const double* row = &design.rows[i * kRowValues];
    v8d lo, hi;
    std::memcpy(&lo, row, sizeof lo);
    std::memcpy(&hi, row + 8, sizeof hi);
    for (int a = 0; a < kTerms; ++a) {
      acc[a][0] += row[a] * lo;
      acc[a][1] += row[a] * hi;
    }
    ++count;
  }
  if (count < kTerms) return false;
  cv::Matx<double, kTerms, kTerms> ata;
  cv::Matx<double, kTerms, 1> aty;
  auto lane = [&](int a, int b) { return b < 8 ? acc[a][0][b] : acc[a][1][b - 8]; };
  for (int a = 0; a < kTerms; ++a) {
    aty(a) = lane(a, kTerms);
    // The upper triangle, mirrored (a symmetric matrix, as the first version filled it).
    for (int b = a; b < kTerms; ++b) ata(a, b) = ata(b, a) = lane(a, b);
  }
  cv::Matx<double, kTerms, 1> x = cv::Matx<double, kTerms, 1>::zeros();
  // SVD: a gray image (r = g = b) makes the monomials collinear; this gives the least-norm fit.
  if (!cv::solve(ata, aty, x, cv::DECOMP_SVD)) return false;
  for (int k = 0; k < kTerms; ++k) {
    if (!std::isfinite(x(k))) return false;
    w[k] = x(k);
  }
  return true;
}

// residual[i] = target - sum_k w[k] * term k, the sum from k = 0 up, for all pairs.
void residuals(const Design& design, const std::array<double, kTerms>& w,
               std::vector<double>& residual) {
  const std::size_t n = design.n;
  std::fill(residual.begin(), residual.end(), 0.0);
  double* v = residual.data();
  for (int k = 0; k < kTerms; ++k) {
    const double* column = &design.columns[k * n];
    const double wk = w[k];
    for (std::size_t i = 0; i < n; ++i) v[i] += column[i] * wk;
  }
  for (std::size_t i = 0; i < n; ++i) v[i] = design.target[i] - v[i];
}

}  // namespace

ColourToNirModel fitColourModel(const std::vector<ColourSample>& samples) {
  ColourToNirModel model;
  model.samples = static_cast<int>(samples.size());
  if (samples.empty()) return model;
  const Design design(samples);
  std::vector<char> use(samples.size(), 1);
  std::vector<double> residual(samples.size()), magnitude(samples.size());
  std::array<double, kTerms> w{};
  int previous = -1;
  for (int round = 0; round < kMaxRounds; ++round) {
    if (!solve(design, use, w)) return model;
    residuals(design, w, residual);
    for (std::size_t i = 0; i < samples.size(); ++i) magnitude[i] = std::abs(residual[i]);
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
    if (use[i]) mean += design.target[i];
  mean /= std::max(model.inliers, 1);
  double total = 0, left = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!use[i]) continue;
    const double dy = design.target[i] - mean;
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
