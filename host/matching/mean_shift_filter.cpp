// Mean-shift filtering with the results of cv::pyrMeanShiftFiltering (default termination: 5
// iterations or a step of at most 1), bit for bit, but parallel over rows and with the window
// sums done 16 pixels at a time. OpenCV's version is single-threaded and tests one window pixel
// at a time; at 640x512 it was 300-400 ms, the largest host stage.
//
// The filter per pixel: starting at (x0, y0) with colour c, average position and colour of the
// window pixels (window +-sp, rounded to whole pixels) whose colour is within sr of c, move there,
// repeat. Each pixel's trajectory reads only the source image, so rows are independent. On a
// pyramid (max_level > 0) the coarse result is upsampled (pyrUp) and only pixels where it has an
// edge (a neighbour differs by >= max(sr^2, 16), dilated by one) are filtered again.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "msstereo/matching.hpp"

namespace msstereo {
namespace {

// 16 int16 lanes (GCC/Clang vector extensions: one AVX2 register, two NEON registers): the
// default window of 11 columns (radius 5) is one chunk; with 8 lanes it took two, the second
// mostly masked.
constexpr int kLanes = 16;
typedef std::int16_t v16s __attribute__((vector_size(2 * kLanes)));
typedef std::int32_t v16i __attribute__((vector_size(4 * kLanes)));
// Window rows x chunks per row, times 255, must stay in an int16 accumulator lane:
// (2 * 12 + 1) rows x 2 chunks x 255 = 12750.
constexpr double kMaxSpatialRadius = 12.0;
constexpr int kMaxChunks = 2;  // (2 * 12 + 1) window columns in 16-lane chunks

inline v16s splat(int v) {
  return v16s{} + static_cast<std::int16_t>(v);
}
inline v16s loadLanes(const std::int16_t* p) {
  v16s v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
// The sum of the 16 lanes, widened to 32 bits first, by halving.
inline int laneSum(v16s v) {
  v16i a = __builtin_convertvector(v, v16i);
  a += __builtin_shufflevector(a, a, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7);
  a += __builtin_shufflevector(a, a, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11);
  a += __builtin_shufflevector(a, a, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13);
  a += __builtin_shufflevector(a, a, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14);
  return a[0];
}

// The source in three int16 planes with kLanes pixels of padding on the right, so a window row
// is read as whole vectors; lanes beyond the window are masked out.
struct Planes {
  int stride = 0;
  std::vector<std::int16_t> c[3];
  explicit Planes(const cv::Mat& src) : stride(src.cols + 2 * kLanes) {
    for (auto& p : c) p.assign(static_cast<std::size_t>(stride) * src.rows, 0);
    cv::parallel_for_(cv::Range(0, src.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        const std::uint8_t* s = src.ptr<std::uint8_t>(y);
        std::int16_t* p0 = &c[0][static_cast<std::size_t>(y) * stride];
        std::int16_t* p1 = &c[1][static_cast<std::size_t>(y) * stride];
        std::int16_t* p2 = &c[2][static_cast<std::size_t>(y) * stride];
        for (int x = 0; x < src.cols; ++x) {
          p0[x] = s[3 * x];
          p1[x] = s[3 * x + 1];
          p2[x] = s[3 * x + 2];
        }
      }
    });
  }
};

struct WindowSums {
  int count = 0, s0 = 0, s1 = 0, s2 = 0, sx = 0, sy = 0;
};

// Sums over the window pixels within colour distance^2 <= isr2 of (c0, c1, c2), the window's
// columns in `Chunks` chunks of kLanes. Colour differences are clamped to `clamp`
// (> sqrt(isr2)) before squaring, which keeps the squares in int16 without changing any
// comparison: a clamped difference fails the test as the true one does. Lanes beyond the window
// get the limit -1, which no distance passes. The sums of the positions come from the counts
// alone, which saves two operations per row: x from each lane's count and the lane's column,
// y from the running counts summed after each row (sum over rows of the count so far = sum of
// count_y * (rows - y)).
template <int Chunks>
WindowSums windowSums(const Planes& pl, int minx, int maxx, int miny, int maxy, int c0, int c1,
                      int c2, int isr2, int clamp) {
  const v16s vc0 = splat(c0), vc1 = splat(c1), vc2 = splat(c2), vclamp = splat(clamp);
  const int width = maxx - minx + 1, rows = maxy - miny + 1;
  // Per chunk: the lanes' offsets from minx, and the limit (-1 beyond the window).
  v16s lane[Chunks], limit[Chunks];
  for (int k = 0; k < Chunks; ++k) {
    for (int i = 0; i < kLanes; ++i) lane[k][i] = static_cast<std::int16_t>(k * kLanes + i);
    limit[k] = lane[k] < splat(width) ? splat(isr2) : splat(-1);
  }
  auto absdiff = [](v16s a, v16s b) {
    const v16s d = a - b;
    return d < 0 ? -d : d;
  };
  auto vmin = [](v16s a, v16s b) { return a < b ? a : b; };
  // Per-lane int16 accumulators: see kMaxSpatialRadius for why they cannot overflow (the counts
  // and running counts stay below rows^2 per lane, the column sums below 31 * rows).
  v16s a0 = splat(0), a1 = a0, a2 = a0, an[Chunks], run[Chunks];
  for (int k = 0; k < Chunks; ++k) an[k] = run[k] = a0;
  const std::size_t start = static_cast<std::size_t>(miny) * pl.stride + minx;
  const std::int16_t *p0 = &pl.c[0][start], *p1 = &pl.c[1][start], *p2 = &pl.c[2][start];
  for (int y = 0; y < rows; ++y, p0 += pl.stride, p1 += pl.stride, p2 += pl.stride)
    for (int k = 0; k < Chunks; ++k) {
      const v16s t0 = loadLanes(p0 + k * kLanes);
      const v16s t1 = loadLanes(p1 + k * kLanes);
      const v16s t2 = loadLanes(p2 + k * kLanes);
      const v16s d0 = vmin(absdiff(t0, vc0), vclamp);
      const v16s d1 = vmin(absdiff(t1, vc1), vclamp);
      const v16s d2 = vmin(absdiff(t2, vc2), vclamp);
      const v16s dist = d0 * d0 + d1 * d1 + d2 * d2;
      const v16s in = dist <= limit[k];  // a true lane is -1
      a0 += t0 & in;
      a1 += t1 & in;
      a2 += t2 & in;
      an[k] -= in;
      run[k] += an[k];
    }
  WindowSums s;
  int column_sum = 0, run_sum = 0;
  for (int k = 0; k < Chunks; ++k) {
    s.count += laneSum(an[k]);
    column_sum += laneSum(lane[k] * an[k]);
    run_sum += laneSum(run[k]);
  }
  s.s0 = laneSum(a0);
  s.s1 = laneSum(a1);
  s.s2 = laneSum(a2);
  s.sx = minx * s.count + column_sum;
  s.sy = miny * s.count + rows * s.count - run_sum;
  return s;
}

// windowSums<1> with two window rows in one vector of 2 * kLanes lanes (rows miny + 2q in the
// lower half, miny + 2q + 1 in the upper one): half the vector operations for a window of up to
// kLanes columns (the default radius of 5: 11 x 11), where the lanes beyond the window are a
// third of a 16-lane vector anyway. The running counts then advance once per pair of rows: with
// P pair steps, N the count and R the running counts summed, the lower half's rows contribute
// 2 (P N_lower - R_lower) and the upper half's 2 (P N_upper - R_upper) + N_upper to
// sum (y - miny). An odd last row fills the lower half only (the upper half loads the same row
// and passes no lane). Every lane sums at most 13 rows, so the int16 bounds of windowSums hold,
// and so do the folded sums of both halves (26 rows at most with kMaxSpatialRadius = 12).
typedef std::int16_t v32s __attribute__((vector_size(4 * kLanes)));

WindowSums windowSumsPaired(const Planes& pl, int minx, int maxx, int miny, int maxy, int c0,
                            int c1, int c2, int isr2, int clamp) {
  auto both = [](v16s lo, v16s hi) {
    return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
                                   17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31);
  };
  auto lower = [](v32s v) {
    return __builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  };
  auto upper = [](v32s v) {
    return __builtin_shufflevector(v, v, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30,
                                   31);
  };
  auto fold = [&](v32s v) { return lower(v) + upper(v); };
  const v32s zero{};
  const v32s vc0 = zero + static_cast<std::int16_t>(c0), vc1 = zero + static_cast<std::int16_t>(c1),
             vc2 = zero + static_cast<std::int16_t>(c2),
             vclamp = zero + static_cast<std::int16_t>(clamp);
  const int width = maxx - minx + 1, rows = maxy - miny + 1;
  v16s lane16;
  for (int i = 0; i < kLanes; ++i) lane16[i] = static_cast<std::int16_t>(i);
  const v16s limit16 = lane16 < splat(width) ? splat(isr2) : splat(-1);
  const v32s limit = both(limit16, limit16);
  const v32s limit_lower_only = both(limit16, splat(-1));
  auto absdiff = [](v32s a, v32s b) {
    const v32s d = a - b;
    return d < 0 ? -d : d;
  };
  auto vmin = [](v32s a, v32s b) { return a < b ? a : b; };
  v32s a0 = zero, a1 = zero, a2 = zero, an = zero, run = zero;
  const std::size_t start = static_cast<std::size_t>(miny) * pl.stride + minx;
  const std::int16_t *p0 = &pl.c[0][start], *p1 = &pl.c[1][start], *p2 = &pl.c[2][start];
  const int steps = (rows + 1) / 2;
  for (int q = 0; q < steps; ++q, p0 += 2 * pl.stride, p1 += 2 * pl.stride, p2 += 2 * pl.stride) {
    const bool pair = 2 * q + 1 < rows;
    const int next = pair ? pl.stride : 0;
    const v32s t0 = both(loadLanes(p0), loadLanes(p0 + next));
    const v32s t1 = both(loadLanes(p1), loadLanes(p1 + next));
    const v32s t2 = both(loadLanes(p2), loadLanes(p2 + next));
    const v32s d0 = vmin(absdiff(t0, vc0), vclamp);
    const v32s d1 = vmin(absdiff(t1, vc1), vclamp);
    const v32s d2 = vmin(absdiff(t2, vc2), vclamp);
    const v32s dist = d0 * d0 + d1 * d1 + d2 * d2;
    const v32s in = dist <= (pair ? limit : limit_lower_only);  // a true lane is -1
    a0 += t0 & in;
    a1 += t1 & in;
    a2 += t2 & in;
    an -= in;
    run += an;
  }
  WindowSums s;
  const v16s counts = fold(an);
  s.count = laneSum(counts);
  const int upper_count = laneSum(upper(an));
  s.s0 = laneSum(fold(a0));
  s.s1 = laneSum(fold(a1));
  s.s2 = laneSum(fold(a2));
  s.sx = minx * s.count + laneSum(lane16 * counts);
  s.sy = miny * s.count + 2 * steps * s.count - 2 * laneSum(fold(run)) + upper_count;
  return s;
}

// lrint(v) for the means, without the call into libm (GCC inlines lrint only under
// -fno-math-errno): the SSE conversion rounds in the current mode, as lrint does.
inline int roundToInt(double v) {
#if defined(__SSE2__)
  return _mm_cvtsd_si32(_mm_set_sd(v));
#else
  return static_cast<int>(std::lrint(v));
#endif
}

// One level: every pixel (mask empty) or the pixels where mask != 0, written into dst.
void filterLevel(const cv::Mat& src, cv::Mat& dst, const cv::Mat& mask, float sp, int isr2,
                 int clamp) {
  const Planes pl(src);
  const int w = src.cols, h = src.rows;
  // Window bounds per centre coordinate, rounded as OpenCV does (float, to nearest even).
  auto bounds = [sp](int size, std::vector<int>& lo, std::vector<int>& hi) {
    lo.resize(size);
    hi.resize(size);
    for (int v = 0; v < size; ++v) {
      lo[v] = std::max(0, static_cast<int>(std::lrintf(static_cast<float>(v) - sp)));
      hi[v] = std::min(size - 1, static_cast<int>(std::lrintf(static_cast<float>(v) + sp)));
    }
  };
  std::vector<int> lo_x, hi_x, lo_y, hi_y;
  bounds(w, lo_x, hi_x);
  bounds(h, lo_y, hi_y);
  static_assert(kMaxChunks == 2, "windowSumsPaired or windowSums<2> below");
  auto sq = [](int d) { return d * d; };
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int i = rows.start; i < rows.end; ++i) {
      const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(i);
      const std::uint8_t* s = src.ptr<std::uint8_t>(i);
      std::uint8_t* d = dst.ptr<std::uint8_t>(i);
      for (int j = 0; j < w; ++j) {
        if (m && !m[j]) continue;
        int x0 = j, y0 = i;
        int c0 = s[3 * j], c1 = s[3 * j + 1], c2 = s[3 * j + 2];
        for (int iter = 0; iter < 5; ++iter) {
          const int minx = lo_x[x0], maxx = hi_x[x0], miny = lo_y[y0], maxy = hi_y[y0];
          const WindowSums ws =
              maxx - minx < kLanes
                  ? windowSumsPaired(pl, minx, maxx, miny, maxy, c0, c1, c2, isr2, clamp)
                  : windowSums<2>(pl, minx, maxx, miny, maxy, c0, c1, c2, isr2, clamp);
          if (ws.count == 0) break;
          // A multiply by the reciprocal, not a division, as OpenCV rounds it.
          const double inv = 1. / ws.count;
          const int x1 = roundToInt(ws.sx * inv);
          const int y1 = roundToInt(ws.sy * inv);
          const int n0 = roundToInt(ws.s0 * inv);
          const int n1 = roundToInt(ws.s1 * inv);
          const int n2 = roundToInt(ws.s2 * inv);
          const bool stop =
              (x0 == x1 && y0 == y1) ||
              std::abs(x1 - x0) + std::abs(y1 - y0) + sq(n0 - c0) + sq(n1 - c1) + sq(n2 - c2) <= 1;
          x0 = x1, y0 = y1;
          c0 = n0, c1 = n1, c2 = n2;
          if (stop) break;
        }
        d[3 * j] = static_cast<std::uint8_t>(c0);
        d[3 * j + 1] = static_cast<std::uint8_t>(c1);
        d[3 * j + 2] = static_cast<std::uint8_t>(c2);
      }
    }
  });
}

// Pixels of the finer level to filter again: where the upsampled coarse result has an edge.
// Marks are set at odd rows and columns (the coarse pixels' positions), then dilated.
cv::Mat edgeMask(const cv::Mat& coarse, cv::Size fine, int isr22) {
  cv::Mat m(fine, CV_8UC1, cv::Scalar(0));
  const int cw = coarse.cols, ch = coarse.rows;
  // Rows in parallel: each writes its own row of the mask.
  cv::parallel_for_(cv::Range(1, std::max(1, ch - 1)), [&](const cv::Range& rows) {
    for (int i = rows.start; i < rows.end; ++i) {
      const int row = 1 + 2 * i;
      if (row >= fine.height) break;
      std::uint8_t* mrow = m.ptr<std::uint8_t>(row);
      for (int j = 1; j < cw - 1; ++j) {
        const cv::Vec3b c = coarse.at<cv::Vec3b>(i, j);
        bool edge = false;
        for (int dy = -1; dy <= 1 && !edge; ++dy)
          for (int dx = -1; dx <= 1 && !edge; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const cv::Vec3b n = coarse.at<cv::Vec3b>(i + dy, j + dx);
            const int d0 = c[0] - n[0], d1 = c[1] - n[1], d2 = c[2] - n[2];
            edge = d0 * d0 + d1 * d1 + d2 * d2 >= isr22;
          }
        mrow[2 * j - 1] = edge;
      }
    }
  });
  cv::dilate(m, m, cv::Mat());
  return m;
}

}  // namespace

void meanShiftFilter(const cv::Mat& src, cv::Mat& dst, double spatial_radius, double color_radius,
                     int max_level) {
  CV_Assert(src.type() == CV_8UC3 && max_level >= 0 && max_level <= 8);
  CV_Assert(spatial_radius > 0 && color_radius > 0);
  const int isr2 = static_cast<int>(std::lrint(color_radius * color_radius));
  const int clamp = std::min(255, static_cast<int>(std::sqrt(static_cast<double>(isr2))) + 1);
  if (spatial_radius > kMaxSpatialRadius || 3 * clamp * clamp > 32767) {
    // Beyond the int16 accumulators' range: OpenCV's own filter gives the same result, slower.
    cv::pyrMeanShiftFiltering(src, dst, spatial_radius, color_radius, max_level);
    return;
  }
  const int isr22 = std::max(isr2, 16);
  std::vector<cv::Mat> pyramid(max_level + 1);
  pyramid[0] = src;
  for (int level = 1; level <= max_level; ++level)
    cv::pyrDown(pyramid[level - 1], pyramid[level],
                cv::Size((pyramid[level - 1].cols + 1) / 2, (pyramid[level - 1].rows + 1) / 2));
  cv::Mat coarse;
  for (int level = max_level; level >= 0; --level) {
    const cv::Mat& s = pyramid[level];
    const float sp = std::max(1.f, static_cast<float>(spatial_radius / (1 << level)));
    cv::Mat out(s.size(), CV_8UC3), mask;
    if (level < max_level) {
      cv::pyrUp(coarse, out, s.size());
      mask = edgeMask(coarse, s.size(), isr22);
    }
    filterLevel(s, out, mask, sp, isr2, clamp);
    coarse = out;
  }
  dst = coarse;
}

}  // namespace msstereo
