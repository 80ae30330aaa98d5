// refineGuesses: every guess takes the colour-weighted median of the reliable disparities around
// it. Checked against a plain double-precision definition on random odd-sized maps and on a
// two-colour scene (core only: also run on aarch64 under qemu, for the vector code);
// test_refine_guesses_real_data.cpp holds the real pairs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "msstereo/matching.hpp"

namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kGuess = 0.05f;  // max_confidence of the calls below
constexpr float kReliable = 0.5f;

struct Reference {
  double total = 0;
  int median = -1, median_low = -1, median_high = -1;  // at half the total, and at 0.5 -+ 0.005
  double near = 0;                                     // weight within 1 bin of the median
};

// The definition, in double with std::exp: samples at even offsets within +-10 px.
Reference reference(const cv::Mat& d, const cv::Mat& c, const cv::Mat& bgr, int x, int y,
                    int max_disparity) {
  const int bins = max_disparity + 2;
  std::vector<double> histogram(bins, 0.0);
  Reference r;
  const cv::Vec3b here = bgr.at<cv::Vec3b>(y, x);
  for (int dy = -10; dy <= 10; dy += 2)
    for (int dx = -10; dx <= 10; dx += 2) {
      const int sx = x + dx, sy = y + dy;
      if (sx < 0 || sy < 0 || sx >= d.cols || sy >= d.rows) continue;
      const float v = d.at<float>(sy, sx);
      if (!std::isfinite(v) || !(c.at<float>(sy, sx) >= kReliable)) continue;
      const cv::Vec3b s = bgr.at<cv::Vec3b>(sy, sx);
      const int distance =
          std::abs(s[0] - here[0]) + std::abs(s[1] - here[1]) + std::abs(s[2] - here[2]);
      const int b = std::min(std::max(static_cast<int>(std::lround(v)), 0), bins - 1);
      histogram[b] += std::exp(-distance / 20.0);
    }
  for (double h : histogram) r.total += h;
  if (r.total <= 1e-3) return r;
  auto medianAt = [&](double fraction) {
    double running = 0;
    for (int b = 0; b < bins; ++b)
      if ((running += histogram[b]) >= fraction * r.total) return b;
    return bins - 1;
  };
  r.median = medianAt(0.5);
  r.median_low = medianAt(0.495);
  r.median_high = medianAt(0.505);
  for (int b = std::max(r.median - 1, 0); b <= std::min(r.median + 1, bins - 1); ++b)
    r.near += histogram[b];
  return r;
}

}  // namespace

TEST(RefineGuesses, MatchesTheDefinitionOnRandomMaps) {
  std::mt19937 rng(7);
  for (const cv::Size size : {cv::Size(37, 23), cv::Size(61, 45), cv::Size(5, 9)}) {
    const int max_disparity = 24;
    cv::Mat d(size, CV_32FC1), c(size, CV_32FC1), bgr(size, CV_8UC3);
    // A few colours with noise, so that weights span the whole range.
    const cv::Vec3b palette[4] = {{20, 200, 40}, {200, 30, 30}, {90, 90, 90}, {25, 190, 60}};
    std::uniform_int_distribution<int> colour(0, 3), noise(-12, 12), kind(0, 9), level(0, 8);
    std::uniform_real_distribution<float> disparity(0.f, max_disparity + 3.f), high(0.5f, 1.f);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        cv::Vec3b p = palette[colour(rng)];
        for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<std::uint8_t>(p[k] + noise(rng));
        bgr.at<cv::Vec3b>(y, x) = p;
        const int k = kind(rng);
        d.at<float>(y, x) = k == 0 ? kNan : disparity(rng);
        // Guesses at every agreement level n / 8 of the fill, reliable pixels, and between.
        c.at<float>(y, x) = k == 0   ? kNan
                            : k <= 5 ? high(rng)
                            : k <= 8 ? kGuess * level(rng) / 8
                                     : 0.3f;
      }
    cv::Mat d2 = d.clone(), c2 = c.clone();
    msstereo::refineGuesses(d2, c2, bgr, max_disparity, kReliable, kGuess);
    int guesses = 0, changed = 0, near_ties = 0;
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const float d0 = d.at<float>(y, x), c0 = c.at<float>(y, x);
        const float d1 = d2.at<float>(y, x), c1 = c2.at<float>(y, x);
        const bool guess = std::isfinite(d0) && c0 < kGuess;
        if (!guess) {
          // Reliable pixels, pixels between, NaN and the guesses all 8 lines agreed on:
          // unchanged.
          if (std::isnan(d0)) {
            EXPECT_TRUE(std::isnan(d1)) << x << "," << y;
          } else {
            EXPECT_EQ(d1, d0) << x << "," << y;
            EXPECT_EQ(c1, c0) << x << "," << y;
          }
          continue;
        }
        ++guesses;
        const Reference r = reference(d, c, bgr, x, y, max_disparity);
        if (r.median < 0) {
          EXPECT_EQ(d1, d0) << "no reliable sample: kept, " << x << "," << y;
          continue;
        }
        ++changed;
        EXPECT_LE(c1, kGuess) << "still a guess";
        // The vector code's exp is within 0.3 %: where half the total lies that close to a bin's
        // edge, the bins within 0.5 % of the half are as right.
        if (r.median_low != r.median_high) {
          ++near_ties;
          EXPECT_GE(d1, static_cast<float>(r.median_low)) << x << "," << y;
          EXPECT_LE(d1, static_cast<float>(r.median_high)) << x << "," << y;
          continue;
        }
        EXPECT_EQ(d1, static_cast<float>(r.median)) << x << "," << y << " in " << size;
        EXPECT_NEAR(c1, kGuess * r.near / r.total, 2e-3 * kGuess) << x << "," << y;
      }
    EXPECT_GT(changed, guesses / 2) << size;
    EXPECT_LE(near_ties, changed / 5 + 1) << size;
  }
}

TEST(RefineGuesses, GuessesTakeTheSurfaceOfTheirOwnColour) {
  // Left of column 30 green grass at disparity 10, right of it a grey post at 30; every pixel of
  // columns 24..35 a guess of 20 (the 8-line fill's mix of both), the rest reliable.
  const cv::Size size(60, 31);
  cv::Mat d(size, CV_32FC1), c(size, CV_32FC1), bgr(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const bool post = x >= 30;
      bgr.at<cv::Vec3b>(y, x) = post ? cv::Vec3b(120, 120, 120) : cv::Vec3b(30, 160, 40);
      const bool guess = x >= 24 && x < 36;
      d.at<float>(y, x) = guess ? 20.f : post ? 30.f : 10.f;
      c.at<float>(y, x) = guess ? kGuess * 3 / 8 : 0.9f;
    }
  msstereo::refineGuesses(d, c, bgr, 40, kReliable, kGuess);
  for (int y = 0; y < size.height; ++y)
    for (int x = 24; x < 36; ++x) {
      EXPECT_EQ(d.at<float>(y, x), x >= 30 ? 30.f : 10.f) << x << "," << y;
      EXPECT_GT(c.at<float>(y, x), 0.9f * kGuess) << "all samples of its colour agree";
    }
}
