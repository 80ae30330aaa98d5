// secondStageRefinement of Algorithm 2: cluster borders are large disparity gradients; flood fill
// finds the clusters between them; small clusters are errors unless proven otherwise and take the
// value of a similar neighbour outside the cluster (or none). The paper notes this discards thin
// objects (its screw rod): with keep_confident_thin a small cluster whose pixels match well is
// kept. Neighbouring pixels of different superpixels are exactly the superpixel adjacency, so the
// flood fill runs on the superpixel graph, which is equivalent and much cheaper than on pixels.
#include <cmath>
#include <limits>

#include "matching/similar_superpixels.hpp"

namespace msstereo {

SuperpixelDisparity refineClusters(const SuperpixelDisparity& input, const SuperpixelStats& stats,
                                   const RefineClusterConfig& config) {
  SuperpixelDisparity out = input;
  if (!config.enabled) return out;
  const int n = static_cast<int>(input.disparity.size());
  std::vector<int> cluster(n, -1);
  std::vector<int> stack;
  std::vector<std::vector<int>> members;
  long long valid_pixels = 0;
  for (int k = 0; k < n; ++k)
    if (!std::isnan(input.disparity[k])) valid_pixels += stats.pixel_count[k];

  for (int seed = 0; seed < n; ++seed) {
    if (cluster[seed] >= 0 || std::isnan(input.disparity[seed])) continue;
    const int id = static_cast<int>(members.size());
    members.emplace_back();
    stack.assign(1, seed);
    cluster[seed] = id;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      members[id].push_back(k);
      for (int j : stats.neighbours[k]) {
        if (cluster[j] >= 0 || std::isnan(input.disparity[j])) continue;
        if (std::fabs(input.disparity[j] - input.disparity[k]) > config.gradient_threshold)
          continue;
        cluster[j] = id;
        stack.push_back(j);
      }
    }
  }

  const double small_limit = config.max_cluster_fraction * static_cast<double>(valid_pixels);
  const double confident = config.confident_cost * 255.0;
  for (const auto& m : members) {
    double pixels = 0, cost = 0;
    for (int k : m)
      pixels += stats.pixel_count[k], cost += double(stats.pixel_count[k]) * input.best_cost[k];
    if (pixels >= small_limit) continue;
    if (config.keep_confident_thin && cost / pixels < confident) continue;
    const int id = cluster[m.front()];
    for (int k : m) {
      int best = -1;
      double best_dist = std::numeric_limits<double>::infinity();
      for (int j : stats.neighbours[k]) {
        if (cluster[j] == id || std::isnan(input.disparity[j])) continue;
        const double dist = cv::norm(stats.mean_bgr[k] - stats.mean_bgr[j]);
        if (dist < best_dist) best_dist = dist, best = j;
      }
      // The replacement must look like the superpixel; otherwise no value is better than a wrong
      // one.
      if (best >= 0 && similarSuperpixels(stats, k, best, 40.0, 30.0, 6.0)) {
        out.disparity[k] = input.disparity[best];
        out.confidence[k] = 0.5f * input.confidence[best];
      } else {
        out.disparity[k] = std::numeric_limits<float>::quiet_NaN();
        out.confidence[k] = 0.f;
      }
    }
  }
  return out;
}

}  // namespace msstereo
