// The matcher's test of the sky mask: the sky is at infinity, so a region that matches reliably
// at a disparity well above 0 is a surface (a white wall, a van, a sheet of paper) that looked
// like sky to the colour and texture tests. The decision is per superpixel: a superpixel follows
// the surface's outline, and the chance matches of plain sky stay far below the share a surface
// with any detail reaches.
//
// The NIR view's texture is judged here too, per superpixel: most of a surface nearer than the
// sky shows NIR detail at the same coordinates, while the sky shows it only in the band beside a
// near object that the NIR camera sees in front of that sky.
//
// The costs must be the local ones (pre-match, box): the semi-global smoothing carries a confident
// disparity from a neighbouring object into any plain region, sky included. Only every second
// pixel of every second row is tested (a share needs no more), and only inside the mask, which
// keeps the stage at a few milliseconds.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <vector>

#include "matching/reliable_match.hpp"
#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

constexpr int kStride = 2;

}  // namespace

cv::Mat removeMatchedSky(const cv::Mat& sky, const cv::Mat& nir_textured,
                         const Superpixels& superpixels, const CostVolume& costs, bool rgb_is_left,
                         const SkyConfig& config, double uniqueness, int lr_tolerance) {
  CV_Assert(sky.type() == CV_8UC1 && superpixels.labels.size() == sky.size());
  CV_Assert(nir_textured.empty() || nir_textured.size() == sky.size());
  CV_Assert(costs.width == sky.cols && costs.height == sky.rows);
  cv::Mat out = sky.clone();
  if (config.matched_share_max >= 1.0 || superpixels.count <= 0 || cv::countNonZero(sky) == 0)
    return out;
  // Per sampled pixel, in parallel: 0 = not tested, 1 = tested, 2 = matched reliably nearer.
  const int rows = (sky.rows + kStride - 1) / kStride, cols = (sky.cols + kStride - 1) / kStride;
  cv::Mat verdict(rows, cols, CV_8UC1);
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      const int y = r * kStride;
      const std::uint8_t* s = sky.ptr<std::uint8_t>(y);
      std::uint8_t* v = verdict.ptr<std::uint8_t>(r);
      for (int c = 0; c < cols; ++c) {
        const int x = c * kStride;
        v[c] = 0;
        if (!s[x]) continue;
        v[c] = 1;
        if (reliableMatchAt(costs, x, y, rgb_is_left, uniqueness, lr_tolerance,
                            config.matched_min_disparity) >= 0)
          v[c] = 2;
      }
    }
  });
  std::vector<int> tested(superpixels.count, 0), matched(superpixels.count, 0);
  std::vector<int> in_sky(superpixels.count, 0), textured(superpixels.count, 0);
  if (!nir_textured.empty()) {
    // The NIR pixel at x shows a reference pixel from x to x + max disparity (RGB left) or x - max
    // (RGB right); its texture counts only where that whole range is in the mask, so that it
    // cannot be an object outside the mask (a post beside the sky) seen by the NIR camera there.
    const int reach = costs.disparities - 1;
    std::vector<int> clear(sky.cols);
    for (int y = 0; y < sky.rows; ++y) {
      const std::uint8_t* s = sky.ptr<std::uint8_t>(y);
      const std::uint8_t* t = nir_textured.ptr<std::uint8_t>(y);
      const int* label = superpixels.labels.ptr<int>(y);
      // clear[x]: how many pixels from x on, towards the reference pixels it may show, are sky.
      for (int i = 0; i < sky.cols; ++i) {
        const int x = rgb_is_left ? sky.cols - 1 - i : i;
        const int prev = i == 0 ? 0 : clear[rgb_is_left ? x + 1 : x - 1];
        clear[x] = s[x] ? prev + 1 : 0;
      }
      for (int x = 0; x < sky.cols; ++x) {
        if (!s[x] || label[x] < 0 || label[x] >= superpixels.count) continue;
        ++in_sky[label[x]];
        const int edge = rgb_is_left ? sky.cols - x : x + 1;  // pixels to the image border
        if (t[x] && clear[x] >= std::min(reach + 1, edge)) ++textured[label[x]];
      }
    }
  }
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* v = verdict.ptr<std::uint8_t>(r);
    const int* label = superpixels.labels.ptr<int>(r * kStride);
    for (int c = 0; c < cols; ++c) {
      const int l = label[c * kStride];
      if (!v[c] || l < 0 || l >= superpixels.count) continue;
      ++tested[l];
      if (v[c] == 2) ++matched[l];
    }
  }
  std::vector<std::uint8_t> surface(superpixels.count, 0);
  bool any = false;
  for (int l = 0; l < superpixels.count; ++l) {
    surface[l] = (tested[l] > 0 && matched[l] > config.matched_share_max * tested[l]) ||
                 (in_sky[l] > 0 && 2 * textured[l] > in_sky[l]);
    any = any || surface[l];
  }
  if (!any) return out;
  for (int y = 0; y < sky.rows; ++y) {
    std::uint8_t* s = out.ptr<std::uint8_t>(y);
    const int* label = superpixels.labels.ptr<int>(y);
    for (int x = 0; x < sky.cols; ++x)
      if (s[x] && label[x] >= 0 && label[x] < superpixels.count && surface[label[x]]) s[x] = 0;
  }
  return out;
}

}  // namespace msstereo
