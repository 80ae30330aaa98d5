// generateStatisticsForSuperpixels of Algorithm 2: mean and variance of colour, pixel count and
// adjacency, plus the mean hue the first refinement compares (circular mean, since hue wraps).
//
// Speed: two passes over the pixels at the same time (cv::parallel_for_ with two tasks), each
// with outputs of its own: the neighbours; the HSV conversion with the hue vectors (doubles, summed
// in raster order as first written) and the counts and colour sums (integers). A run of pixels of
// one label is summed in registers. The per-superpixel results are then computed in parallel.
// Bit-exact with the single pass (tests/test_speed_stages.cpp, tests/test_speed_real_data.cpp).
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// Rows converted to HSV at a time (a small buffer instead of an HSV image).
constexpr int kHsvRows = 16;

// Per label, in one pass over the image (the runs of a label found once for both): the hue vector
// sums weighted by saturation (doubles, in raster order), and the pixel counts, colour sums and
// squares (integers).
void colourAndHueSums(const Superpixels& superpixels, const cv::Mat& rgb8,
                      std::vector<double>& hue_c, std::vector<double>& hue_s,
                      std::vector<int>& count, std::vector<std::int64_t>& sum,
                      std::vector<std::int64_t>& sum_sq) {
  // cos/sin of the 256 possible hues and the saturations / 255 from tables (the same values the
  // per-pixel calls and divisions gave).
  double cos_tab[256], sin_tab[256], sat_tab[256];
  for (int v = 0; v < 256; ++v) {
    const double angle = v * (2.0 * M_PI / 256.0);
    cos_tab[v] = std::cos(angle);
    sin_tab[v] = std::sin(angle);
    sat_tab[v] = v / 255.0;
  }
  cv::Mat hsv;
  const int w = rgb8.cols, h = rgb8.rows;
  for (int yc = 0; yc < h; yc += kHsvRows) {
    const int rows = std::min(kHsvRows, h - yc);
    cv::cvtColor(rgb8.rowRange(yc, yc + rows), hsv, cv::COLOR_BGR2HSV_FULL);  // hue 0..255
    for (int y = yc; y < yc + rows; ++y) {
      const int* l = superpixels.labels.ptr<int>(y);
      const std::uint8_t* hv = hsv.ptr<std::uint8_t>(y - yc);
      const std::uint8_t* bgr = rgb8.ptr<std::uint8_t>(y);
      for (int x = 0; x < w;) {
        const int k = l[x], x0 = x;
        double c = hue_c[k], s = hue_s[k];
        std::int64_t s0 = 0, s1 = 0, s2 = 0, q0 = 0, q1 = 0, q2 = 0;
        for (; x < w && l[x] == k; ++x) {
          // Hue of grey pixels is meaningless; weight each pixel's hue vector by its saturation.
          const double sat = sat_tab[hv[3 * x + 1]];
          c += sat * cos_tab[hv[3 * x]];
          s += sat * sin_tab[hv[3 * x]];
          const int v0 = bgr[3 * x], v1 = bgr[3 * x + 1], v2 = bgr[3 * x + 2];
          s0 += v0, s1 += v1, s2 += v2;
          q0 += v0 * v0, q1 += v1 * v1, q2 += v2 * v2;
        }
        hue_c[k] = c;
        hue_s[k] = s;
        count[k] += x - x0;
        std::int64_t* sk = &sum[3 * static_cast<std::size_t>(k)];
        std::int64_t* qk = &sum_sq[3 * static_cast<std::size_t>(k)];
        sk[0] += s0, sk[1] += s1, sk[2] += s2;
        qk[0] += q0, qk[1] += q1, qk[2] += q2;
      }
    }
  }
}

// The 4-neighbours of every label (unsorted, with repeats).
void neighbourLists(const Superpixels& superpixels, std::vector<std::vector<int>>& neighbours) {
  // Room for the usual few neighbours at once (one allocation instead of several growths).
  for (auto& nb : neighbours) nb.reserve(16);
  // A boundary repeats the same neighbour along its length; comparing with the last one added
  // keeps the lists short before the sort.
  auto addNeighbour = [&](int a, int b) {
    auto& na = neighbours[a];
    if (na.empty() || na.back() != b) na.push_back(b);
    auto& nb = neighbours[b];
    if (nb.empty() || nb.back() != a) nb.push_back(a);
  };
  const cv::Mat& labels = superpixels.labels;
  const int w = labels.cols, h = labels.rows;
  // Sixteen pixels at a time: the lanes whose right or lower neighbour has another label, as bits
  // (most pixels are inside their superpixel, so most bits are 0 and no branch is taken for them).
  typedef int v16i __attribute__((vector_size(64)));
  typedef char v16c __attribute__((vector_size(16)));
  auto bits16 = [](v16i differs) {
    const v16c b = __builtin_convertvector(differs, v16c);
    std::uint64_t words[2];
    std::memcpy(words, &b, sizeof words);
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "lane order of the words");
    return static_cast<unsigned>(((words[0] & 0x0101010101010101ull) * 0x0102040810204080ull) >>
                                 56) |
           static_cast<unsigned>(((words[1] & 0x0101010101010101ull) * 0x0102040810204080ull) >> 56)
               << 8;
  };
  for (int y = 0; y < h; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* below = y + 1 < h ? labels.ptr<int>(y + 1) : nullptr;
    int x = 0;
    for (; x + 16 < w; x += 16) {  // x + 16 < w: the right neighbours are inside the row
      v16i here, right;
      std::memcpy(&here, l + x, sizeof here);
      std::memcpy(&right, l + x + 1, sizeof right);
      unsigned across = bits16(here != right), down = 0;
      if (below) {
        v16i under;
        std::memcpy(&under, below + x, sizeof under);
        down = bits16(here != under);
      }
      for (unsigned b = across | down; b != 0; b &= b - 1) {
        const int i = x + __builtin_ctz(b);
        if (across >> (i - x) & 1) addNeighbour(l[i], l[i + 1]);
        if (down >> (i - x) & 1) addNeighbour(l[i], below[i]);
      }
    }
    for (; x < w; ++x) {
      const int k = l[x];
      if (x + 1 < w && l[x + 1] != k) addNeighbour(k, l[x + 1]);
      if (below && below[x] != k) addNeighbour(k, below[x]);
    }
  }
}

}  // namespace

SuperpixelStats computeSuperpixelStats(const Superpixels& superpixels, const cv::Mat& rgb8) {
  CV_Assert(rgb8.type() == CV_8UC3 && rgb8.size() == superpixels.labels.size());
  CV_Assert(superpixels.labels.type() == CV_32SC1);
  const int n = superpixels.count;
  SuperpixelStats s;
  s.pixel_count.assign(n, 0);
  s.mean_bgr.assign(n, cv::Vec3f(0, 0, 0));
  s.color_variance.assign(n, 0.f);
  s.mean_hue.assign(n, 0.f);
  s.hue_concentration.assign(n, 0.f);
  s.neighbours.assign(n, {});
  if (n <= 0) return s;

  std::vector<std::int64_t> sum(3 * static_cast<std::size_t>(n), 0), sum_sq(sum.size(), 0);
  std::vector<double> hue_c(n, 0.0), hue_s(n, 0.0);
  cv::parallel_for_(
      cv::Range(0, 2),
      [&](const cv::Range& range) {
        for (int task = range.start; task < range.end; ++task)
          if (task == 0)
            neighbourLists(superpixels, s.neighbours);
          else
            colourAndHueSums(superpixels, rgb8, hue_c, hue_s, s.pixel_count, sum, sum_sq);
      },
      2);

  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      auto& nb = s.neighbours[k];
      if (nb.size() <= 32) {
        // The usual short list: insertion sort (the same sorted list as std::sort, faster).
        for (std::size_t i = 1; i < nb.size(); ++i) {
          const int v = nb[i];
          std::size_t j = i;
          for (; j > 0 && nb[j - 1] > v; --j) nb[j] = nb[j - 1];
          nb[j] = v;
        }
      } else {
        std::sort(nb.begin(), nb.end());
      }
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      const double cnt = std::max(1, s.pixel_count[k]);
      double var = 0;
      for (int ch = 0; ch < 3; ++ch) {
        const double m = static_cast<double>(sum[3 * k + ch]) / cnt;
        s.mean_bgr[k][ch] = static_cast<float>(m);
        var += std::max(0.0, static_cast<double>(sum_sq[3 * k + ch]) / cnt - m * m);
      }
      s.color_variance[k] = static_cast<float>(var / 3.0);
      double deg = std::atan2(hue_s[k], hue_c[k]) * 180.0 / M_PI;
      if (deg < 0) deg += 360.0;
      s.mean_hue[k] = static_cast<float>(deg);
      s.hue_concentration[k] = static_cast<float>(std::hypot(hue_c[k], hue_s[k]) / cnt);
    }
  });
  return s;
}

}  // namespace msstereo
