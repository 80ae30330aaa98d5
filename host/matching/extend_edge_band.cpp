// The band at the NIR-facing image edge (matcher v2's filling, after fillMissingDisparity). With
// RGB left, a pixel at column x < d has its match outside the NIR image, so neither the cost
// volume nor the left-right check knows its disparity: its winner is some smaller d that lands
// inside, usually rejected, and the fill from 8 directions sees mostly other band pixels and
// takes the far side where the rejected winner looked occluded. Measured on xspectral-middlebury
// (2005 sets, ground truth of both views): 8-10 % of the known pixels lie in this band, and 87-100
// % of them were wrong, most by 20-60 px too small. A surface that crosses the image edge keeps
// its disparity along the row (exactly so for a fronto-parallel surface, and for the ground plane
// of a level camera, whose disparity depends on the row only), so the band takes the disparity of
// the row's first reliable pixel whose match lies inside.
//
// That pixel must start a run of agreeing reliable pixels. A pixel of the band whose true match
// lies outside still has a winner inside (a smaller disparity), and now and then that winner
// passes the left-right check by chance: such a pixel stands alone, where a surface that is really
// matched gives a run of reliable pixels with one disparity. Measured on the 8 xspectral-middlebury
// sets: the first reliable pixel of a row had the true disparity in 12-69 % of the rows (laundry
// 12 %, reindeer 18 %, art 69 %), most of the wrong ones 15-40 px too small and a few columns
// from the edge; asking for a run moved the mean bad-2 from 29.1 to 28.5 % (warped 11.1 to 11.0 %).
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// The run that makes a reliable pixel an anchor: of the kRunWindow pixels from it towards the
// interior, at least kRunMinReliable are reliable and kRunAgreeing of every 10 of those lie within
// kRunTolerance of its disparity.
constexpr int kRunWindow = 16;
constexpr int kRunMinReliable = 8;
constexpr int kRunAgreeing = 8;
constexpr float kRunTolerance = 1.f;

}  // namespace

void extendEdgeBand(cv::Mat& disparity, cv::Mat& confidence, const cv::Mat& fillable,
                    bool rgb_is_left, int band, float reliable_confidence, float max_confidence) {
  CV_Assert(disparity.type() == CV_32FC1 && confidence.type() == CV_32FC1 &&
            confidence.size() == disparity.size());
  CV_Assert(fillable.empty() ||
            (fillable.type() == CV_8UC1 && fillable.size() == disparity.size()));
  const int w = disparity.cols;
  const int width = std::min(std::max(band, 0), w);
  cv::parallel_for_(cv::Range(0, disparity.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* d = disparity.ptr<float>(y);
      float* c = confidence.ptr<float>(y);
      const std::uint8_t* f = fillable.empty() ? nullptr : fillable.ptr<std::uint8_t>(y);
      // Column i from the NIR-facing edge.
      auto column = [&](int i) { return rgb_is_left ? i : w - 1 - i; };
      auto reliable = [&](int x) { return std::isfinite(d[x]) && c[x] >= reliable_confidence; };
      // The first reliable pixel, from that edge, whose match lies inside the NIR image and that
      // starts a run of reliable pixels with its disparity.
      auto startsRun = [&](int i) {
        const float v = d[column(i)];
        int count = 0, agreeing = 0;
        for (int k = i; k < std::min(i + kRunWindow, w); ++k) {
          const int x = column(k);
          if (!reliable(x)) continue;
          ++count;
          if (std::fabs(d[x] - v) <= kRunTolerance) ++agreeing;
        }
        return count >= kRunMinReliable && agreeing * 10 >= kRunAgreeing * count;
      };
      int first = -1;
      for (int i = 0; i < w; ++i) {
        const int x = column(i);
        if (reliable(x) && i >= d[x] && startsRun(i)) {
          first = i;
          break;
        }
      }
      if (first < 0) continue;
      const float value = d[column(first)];
      for (int i = 0; i < std::min(first, width); ++i) {
        const int x = column(i);
        // Only guesses are replaced: a pixel with a disparity below the reliable confidence that
        // may be filled (never the sky or the gray card).
        if (!std::isfinite(d[x]) || c[x] >= reliable_confidence || (f && !f[x])) continue;
        d[x] = value;
        c[x] = max_confidence;
      }
    }
  });
}

}  // namespace msstereo
