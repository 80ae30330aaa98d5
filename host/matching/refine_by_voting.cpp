// firstStageRefinement of Algorithm 2: "the mean hue and variance ... identify neighbouring
// superpixels that appear similar ... a voting scheme is employed to determine the most suitable
// value for each superpixel such that it is consistent with its neighbouring similar superpixels".
// Our voting: every similar neighbour and the superpixel itself vote with weight pixel count x
// confidence; the value with the largest support (votes within disparity_tolerance) wins unless
// the superpixel's own value already has min_agreement of the support. Updates are computed
// from the previous iteration only (Jacobi), so the result does not depend on label order, and
// the superpixels of an iteration run in parallel.
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <vector>

#include "matching/similar_superpixels.hpp"

namespace msstereo {

SuperpixelDisparity refineByVoting(const SuperpixelDisparity& input, const SuperpixelStats& stats,
                                   const RefineVoteConfig& config) {
  SuperpixelDisparity cur = input;
  const int n = static_cast<int>(cur.disparity.size());
  if (config.iterations <= 0 || n == 0) return cur;
  // Which neighbours are similar depends on the statistics only: decided once, not per
  // iteration.
  std::vector<std::vector<int>> similar(n);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k)
      for (int j : stats.neighbours[k])
        if (similarSuperpixels(stats, k, j, config.color_tolerance, config.hue_tolerance,
                               config.variance_ratio))
          similar[k].push_back(j);
  });
  for (int it = 0; it < config.iterations; ++it) {
    SuperpixelDisparity next = cur;
    // Each superpixel reads only the previous iteration: superpixels in parallel.
    cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
      std::vector<std::pair<float, double>> votes;
      for (int k = range.start; k < range.end; ++k) {
        votes.clear();
        double total = 0;
        auto vote = [&](int j) {
          if (std::isnan(cur.disparity[j])) return;
          const double wgt = stats.pixel_count[j] * std::max(0.05f, cur.confidence[j]);
          votes.emplace_back(cur.disparity[j], wgt);
          total += wgt;
        };
        vote(k);
        for (int j : similar[k]) vote(j);
        if (votes.empty() || total <= 0) continue;
        auto supportOf = [&](float value, double* mean) {
          double s = 0, m = 0;
          for (const auto& v : votes)
            if (std::fabs(v.first - value) <= config.disparity_tolerance)
              s += v.second, m += v.second * v.first;
          if (mean) *mean = s > 0 ? m / s : value;
          return s;
        };
        if (!std::isnan(cur.disparity[k]) &&
            supportOf(cur.disparity[k], nullptr) >= config.min_agreement * total)
          continue;
        double best = -1, best_mean = 0;
        for (const auto& v : votes) {
          double mean;
          const double s = supportOf(v.first, &mean);
          if (s > best) best = s, best_mean = mean;
        }
        next.disparity[k] = static_cast<float>(best_mean);
        next.confidence[k] = static_cast<float>(std::min(1.0, best / total) * 0.5 +
                                                0.5 * std::max(0.f, cur.confidence[k]));
      }
    });
    cur = std::move(next);
  }
  return cur;
}

}  // namespace msstereo
