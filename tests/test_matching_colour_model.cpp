// The colour model of the NIR band (fitColourModel, sampleMatchedColours, predictNirFromColour)
// and mergeDescriptorBits: the fit recovers a known model through a third of wrong pairs and
// refuses what it cannot explain, the sampler pairs exactly the reliable matches of a volume, the
// prediction follows the model's formula, the merge takes every bit from the right image, the
// flat-prediction mask marks where the prediction lost the gray image's texture. The fit gives
// the bits of its first, scalar version (colour_model_reference.hpp).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "colour_model_reference.hpp"
#include "msstereo/matching.hpp"

namespace {

using msstereo::ColourSample;
using msstereo::ColourToNirModel;

// The model's value (0..255 scale) for a colour, in double.
double modelValue(const ColourToNirModel& m, int b, int g, int r) {
  const double rr = r / 255.0, gg = g / 255.0, bb = b / 255.0;
  const double f[10] = {1, rr, gg, bb, rr * rr, gg * gg, bb * bb, rr * gg, rr * bb, gg * bb};
  double v = 0;
  for (int k = 0; k < 10; ++k) v += f[k] * m.weights[k];
  return 255.0 * v;
}

// A plausible NIR response: vegetation-like (green over red) bright, a mild quadratic.
ColourToNirModel truthModel() {
  ColourToNirModel m;
  m.weights = {0.10, -0.30, 0.90, 0.20, 0.25, -0.35, 0.05, 0.20, -0.10, 0.05};
  return m;
}

std::uint8_t clampToByte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::min(255.0, std::max(0.0, v))));
}

std::vector<ColourSample> samplesOf(const ColourToNirModel& truth, int n, double outlier_share,
                                    cv::RNG& rng) {
  std::vector<ColourSample> s(n);
  for (ColourSample& c : s) {
    c.b = static_cast<std::uint8_t>(rng.uniform(0, 256));
    c.g = static_cast<std::uint8_t>(rng.uniform(0, 256));
    c.r = static_cast<std::uint8_t>(rng.uniform(0, 256));
    c.nir = rng.uniform(0.0, 1.0) < outlier_share
                ? static_cast<std::uint8_t>(rng.uniform(0, 256))
                : clampToByte(modelValue(truth, c.b, c.g, c.r) + rng.gaussian(2.0));
  }
  return s;
}

TEST(MatchingColourModel, FitRecoversAModelThroughWrongPairs) {
  cv::RNG rng(11);
  const ColourToNirModel truth = truthModel();
  const ColourToNirModel fit = msstereo::fitColourModel(samplesOf(truth, 20000, 0.35, rng));
  EXPECT_TRUE(fit.usable);
  EXPECT_EQ(fit.samples, 20000);
  // The trimming keeps the right pairs (65 %) and drops most wrong ones.
  EXPECT_GT(fit.inliers, 12000);
  EXPECT_LT(fit.inliers, 15500);
  EXPECT_GE(fit.r2, ColourToNirModel::kMinR2);
  // Predictions within 1.5 grey levels of the truth over the colour cube (wrong pairs alone would
  // pull an untrimmed fit tens of levels towards mid-grey).
  double worst = 0;
  for (int b = 0; b < 256; b += 15)
    for (int g = 0; g < 256; g += 15)
      for (int r = 0; r < 256; r += 15) {
        const double t = modelValue(truth, b, g, r);
        if (t < 2 || t > 253) continue;  // clamped in the samples
        worst = std::max(worst, std::abs(modelValue(fit, b, g, r) - t));
      }
  EXPECT_LT(worst, 1.5);
}

TEST(MatchingColourModel, FitRefusesTooFewPairsAndNirThatColourDoesNotExplain) {
  cv::RNG rng(5);
  const ColourToNirModel truth = truthModel();
  const ColourToNirModel few =
      msstereo::fitColourModel(samplesOf(truth, ColourToNirModel::kMinSamples - 1, 0.0, rng));
  EXPECT_FALSE(few.usable);
  EXPECT_GT(few.r2, 0.9);  // a good fit, but on too few pairs
  const ColourToNirModel unrelated = msstereo::fitColourModel(samplesOf(truth, 20000, 1.0, rng));
  EXPECT_FALSE(unrelated.usable);
  EXPECT_LT(unrelated.r2, 0.05);
  const ColourToNirModel none = msstereo::fitColourModel({});
  EXPECT_FALSE(none.usable);
  EXPECT_EQ(none.samples, 0);
  // Constant NIR: no variance to explain.
  std::vector<ColourSample> flat = samplesOf(truth, 5000, 0.0, rng);
  for (ColourSample& s : flat) s.nir = 77;
  EXPECT_FALSE(msstereo::fitColourModel(flat).usable);
}

TEST(MatchingColourModel, GrayColoursGiveTheLeastNormFit) {
  // r = g = b: the ten monomials collapse to 1, v, v^2; the fit must still predict.
  std::vector<ColourSample> s;
  for (int i = 0; i < 4000; ++i) {
    const int v = i % 256;
    const double nir = 20 + 0.5 * v + 0.0008 * v * v;
    s.push_back({static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v),
                 static_cast<std::uint8_t>(v), clampToByte(nir)});
  }
  const ColourToNirModel fit = msstereo::fitColourModel(s);
  ASSERT_TRUE(fit.usable);
  for (int v = 0; v < 256; v += 5)
    EXPECT_NEAR(modelValue(fit, v, v, v), 20 + 0.5 * v + 0.0008 * v * v, 0.8) << v;
}

// The same bits in the optimised x86-64 build, which the pipeline's outputs depend on (its
// disparity maps did not change). Elsewhere the compiler may fuse a multiply and an add into one
// rounding in one version and not in the other (the sanitizer build does so in the reference's
// residuals, other targets may too), which moves the last bits: there, 1e-9 relative.
void expectSameValue(double fast, double ref, const std::string& what) {
#if defined(__x86_64__) && defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
  EXPECT_EQ(std::memcmp(&fast, &ref, sizeof ref), 0) << what << ": " << fast << " " << ref;
#else
  EXPECT_NEAR(fast, ref, 1e-9 * std::max(1.0, std::abs(ref))) << what;
#endif
}

TEST(MatchingColourModel, FitGivesTheBitsOfTheScalarFirstVersion) {
  // Every size class the vector sums meet (none, fewer pairs than terms, about kMinSamples, tens
  // of thousands), gray and coloured pairs, no, a third and only wrong pairs.
  cv::RNG rng(23);
  const ColourToNirModel truth = truthModel();
  int compared = 0;
  for (const int n : {0, 1, 9, 10, 11, 37, 999, 1000, 4001, 20000, 33333})
    for (const double wrong : {0.0, 0.35, 1.0})
      for (const bool gray : {false, true}) {
        std::vector<ColourSample> s = samplesOf(truth, n, wrong, rng);
        if (gray)
          for (ColourSample& c : s) c.g = c.r = c.b;
        const ColourToNirModel fast = msstereo::fitColourModel(s);
        const ColourToNirModel ref = msstereo::test::referenceFitColourModel(s);
        SCOPED_TRACE(testing::Message() << n << " pairs, " << wrong << " wrong, gray " << gray);
        EXPECT_EQ(fast.samples, ref.samples);
        EXPECT_EQ(fast.inliers, ref.inliers);
        EXPECT_EQ(fast.usable, ref.usable);
        expectSameValue(fast.r2, ref.r2, "r2");
        for (int k = 0; k < ColourToNirModel::kTerms; ++k)
          expectSameValue(fast.weights[k], ref.weights[k], "weight " + std::to_string(k));
        compared += ref.inliers > 0;
      }
  EXPECT_GE(compared, 40);  // the fits that got as far as trimming
}

TEST(MatchingColourModel, PredictionFollowsTheModelAndClamps) {
  cv::RNG rng(3);
  cv::Mat rgb(37, 53, CV_8UC3);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  ColourToNirModel m = truthModel();
  const cv::Mat p = msstereo::predictNirFromColour(rgb, m);
  ASSERT_EQ(p.type(), CV_8UC1);
  ASSERT_EQ(p.size(), rgb.size());
  for (int y = 0; y < rgb.rows; ++y)
    for (int x = 0; x < rgb.cols; ++x) {
      const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
      const double want = std::min(255.0, std::max(0.0, modelValue(m, c[0], c[1], c[2])));
      // Float arithmetic: a value within 1e-3 of a half level may round either way.
      EXPECT_LE(std::abs(p.at<std::uint8_t>(y, x) - want), 0.5 + 1e-3) << x << "," << y;
    }
  m.weights = {2.0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(cv::countNonZero(msstereo::predictNirFromColour(rgb, m) != 255), 0);
  m.weights = {-1.0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(cv::countNonZero(msstereo::predictNirFromColour(rgb, m)), 0);
  EXPECT_THROW(msstereo::predictNirFromColour(cv::Mat(4, 4, CV_8UC1), m), std::invalid_argument);
}

// A volume whose reference pixel (x, y) matches at disparity truth(x, y) with cost 10 and costs
// 200 elsewhere, except the pixels of `flat` rows, whose costs are all 50 (ambiguous).
msstereo::CostVolume volumeWithTruth(int w, int h, int disparities, const cv::Mat& truth,
                                     int flat_row) {
  msstereo::CostVolume v;
  v.width = w, v.height = h, v.disparities = disparities;
  v.cost.assign(static_cast<std::size_t>(w) * h * disparities, 200);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* c = v.at(x, y);
      if (y == flat_row) {
        std::fill(c, c + disparities, 50);
        continue;
      }
      c[truth.at<int>(y, x)] = 10;
    }
  return v;
}

TEST(MatchingColourModel, SamplerPairsExactlyTheReliableMatches) {
  cv::RNG rng(9);
  const int w = 41, h = 23, disparities = 6;
  cv::Mat rgb(h, w, CV_8UC3), nir(h, w, CV_8UC1);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  rng.fill(nir, cv::RNG::UNIFORM, 0, 256);
  for (const bool rgb_is_left : {true, false}) {
    // Constant disparity 3: every reference pixel whose match is inside the NIR image is
    // reliable, and its other-view winner agrees.
    cv::Mat truth(h, w, CV_32SC1, cv::Scalar(3));
    const msstereo::CostVolume v = volumeWithTruth(w, h, disparities, truth, 4);
    cv::Mat skip(h, w, CV_8UC1, cv::Scalar(0));
    skip(cv::Rect(10, 0, 6, h)).setTo(255);
    const std::vector<ColourSample> s =
        msstereo::sampleMatchedColours(rgb, nir, v, skip, rgb_is_left, 0.05, 1);
    std::size_t i = 0;
    for (int y = 0; y < h; y += 4)
      for (int x = 0; x < w; x += 4) {
        const int xo = rgb_is_left ? x - 3 : x + 3;
        if (y == 4 || skip.at<std::uint8_t>(y, x) || xo < 0 || xo >= w) continue;
        ASSERT_LT(i, s.size()) << x << "," << y;
        const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
        EXPECT_EQ(s[i].b, c[0]);
        EXPECT_EQ(s[i].g, c[1]);
        EXPECT_EQ(s[i].r, c[2]);
        EXPECT_EQ(s[i].nir, nir.at<std::uint8_t>(y, xo)) << x << "," << y << " " << rgb_is_left;
        ++i;
      }
    EXPECT_EQ(i, s.size());
  }
  // A match the other view's winner contradicts is no pair: reference pixel 20 of row 0 claims
  // disparity 5, but NIR pixel 15's winner is the reference pixel 18 at disparity 3.
  cv::Mat truth(h, w, CV_32SC1, cv::Scalar(3));
  truth.at<int>(0, 20) = 5;
  const msstereo::CostVolume v = volumeWithTruth(w, h, disparities, truth, -1);
  const std::vector<ColourSample> s =
      msstereo::sampleMatchedColours(rgb, nir, v, cv::Mat(), true, 0.05, 1);
  for (const ColourSample& c : s) {
    const cv::Vec3b p = rgb.at<cv::Vec3b>(0, 20);
    EXPECT_FALSE(c.b == p[0] && c.g == p[1] && c.r == p[2] && c.nir == nir.at<std::uint8_t>(0, 15));
  }
  EXPECT_THROW(msstereo::sampleMatchedColours(rgb, nir(cv::Rect(0, 0, w - 1, h)), v, cv::Mat(),
                                              true, 0.05, 1),
               std::invalid_argument);
}

TEST(MatchingColourModel, MergeTakesEachBitFromItsImage) {
  cv::RNG rng(21);
  msstereo::DescriptorImage a, b, out;
  a.width = b.width = 29, a.height = b.height = 17;
  a.bits.resize(29 * 17), b.bits.resize(29 * 17);
  for (std::size_t i = 0; i < a.bits.size(); ++i) {
    a.bits[i] = (static_cast<std::uint64_t>(rng.next()) << 32) | rng.next();
    b.bits[i] = (static_cast<std::uint64_t>(rng.next()) << 32) | rng.next();
  }
  const std::uint64_t m = msstereo::kGrayHalfBits;
  msstereo::mergeDescriptorBits(a, b, m, out);
  ASSERT_EQ(out.bits.size(), a.bits.size());
  EXPECT_EQ(out.width, 29);
  EXPECT_EQ(out.height, 17);
  for (std::size_t i = 0; i < a.bits.size(); ++i) {
    for (int bit = 0; bit < 64; ++bit) {
      const std::uint64_t one = std::uint64_t{1} << bit;
      const std::uint64_t want = (m & one) ? (a.bits[i] & one) : (b.bits[i] & one);
      ASSERT_EQ(out.bits[i] & one, want) << i << " bit " << bit;
    }
  }
  // In place, over either input.
  msstereo::DescriptorImage a2 = a, b2 = b;
  msstereo::mergeDescriptorBits(a2, b, m, a2);
  msstereo::mergeDescriptorBits(a, b2, m, b2);
  for (std::size_t i = 0; i < a.bits.size(); ++i) {
    EXPECT_EQ(a2.bits[i], out.bits[i]);
    EXPECT_EQ(b2.bits[i], out.bits[i]);
  }
  // Half the bits from each image: 32 of 64, two of each offset's four comparisons.
  EXPECT_EQ(__builtin_popcountll(m), 32);
  // `whole`: every bit from `a` where it is set, the masked merge elsewhere; in place too.
  cv::Mat whole(17, 29, CV_8UC1);
  rng.fill(whole, cv::RNG::UNIFORM, 0, 2);
  whole *= 255;
  msstereo::DescriptorImage w_out, a3 = a;
  msstereo::mergeDescriptorBits(a, b, m, w_out, whole);
  msstereo::mergeDescriptorBits(a3, b, m, a3, whole);
  int whole_pixels = 0;
  for (std::size_t i = 0; i < a.bits.size(); ++i) {
    const bool all = whole.data[i] != 0;
    whole_pixels += all;
    ASSERT_EQ(w_out.bits[i], all ? a.bits[i] : out.bits[i]) << i;
    ASSERT_EQ(a3.bits[i], w_out.bits[i]) << i;
  }
  EXPECT_GT(whole_pixels, 100);  // both kinds of pixel were tested
  EXPECT_LT(whole_pixels, 29 * 17 - 100);
  EXPECT_THROW(msstereo::mergeDescriptorBits(a, b, m, w_out, cv::Mat(16, 29, CV_8UC1)),
               std::invalid_argument);
  EXPECT_THROW(msstereo::mergeDescriptorBits(a, b, m, w_out, cv::Mat(17, 29, CV_32FC1)),
               std::invalid_argument);
  b.bits.pop_back();
  EXPECT_THROW(msstereo::mergeDescriptorBits(a, b, m, out), std::invalid_argument);
}

// flatPredictionMask on a textured gray image whose prediction keeps the texture (at a quarter of
// its contrast: the normalisation by the median makes that no loss) except in a flat rectangle:
// the mask is set in the rectangle (away from its border by the box radius) and nowhere farther
// than the box radius from it.
TEST(MatchingColourModel, FlatPredictionMaskFindsWhereThePredictionLostTheTexture) {
  cv::RNG rng(5);
  const int w = 67, h = 41, radius = 3;
  cv::Mat gray(h, w, CV_8UC1);
  rng.fill(gray, cv::RNG::UNIFORM, 0, 256);
  cv::Mat predicted;
  gray.convertTo(predicted, CV_8UC1, 0.25, 90);
  const cv::Rect flat(20, 9, 25, 17);
  predicted(flat).setTo(120);
  const cv::Mat mask = msstereo::flatPredictionMask(predicted, gray, radius, 0.3);
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), gray.size());
  const cv::Rect inner(flat.x + radius, flat.y + radius, flat.width - 2 * radius,
                       flat.height - 2 * radius);
  const cv::Rect near(flat.x - radius, flat.y - radius, flat.width + 2 * radius,
                      flat.height + 2 * radius);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Point p(x, y);
      if (inner.contains(p)) ASSERT_EQ(mask.at<std::uint8_t>(y, x), 255) << p;
      if (!near.contains(p)) ASSERT_EQ(mask.at<std::uint8_t>(y, x), 0) << p;
    }
  // A prediction as textured as the gray image: nowhere; ratio 0: nowhere either.
  EXPECT_EQ(cv::countNonZero(msstereo::flatPredictionMask(gray, gray, radius, 0.3)), 0);
  EXPECT_EQ(cv::countNonZero(msstereo::flatPredictionMask(predicted, gray, radius, 0.0)), 0);
  // A flat gray image: the prediction is never flatter than it.
  EXPECT_EQ(cv::countNonZero(msstereo::flatPredictionMask(
                predicted, cv::Mat(h, w, CV_8UC1, cv::Scalar(40)), radius, 0.3)),
            0);
  // Bad arguments name what is wrong.
  EXPECT_THROW(msstereo::flatPredictionMask(predicted, gray(cv::Rect(0, 0, 10, 10)), radius, 0.3),
               std::invalid_argument);
  cv::Mat gray16;
  gray.convertTo(gray16, CV_16UC1);
  EXPECT_THROW(msstereo::flatPredictionMask(predicted, gray16, radius, 0.3), std::invalid_argument);
  EXPECT_THROW(msstereo::flatPredictionMask(predicted, gray, 0, 0.3), std::invalid_argument);
  EXPECT_THROW(msstereo::flatPredictionMask(predicted, gray, radius, -0.1), std::invalid_argument);
  EXPECT_THROW(msstereo::flatPredictionMask(predicted, gray, radius, std::nan("")),
               std::invalid_argument);
}

}  // namespace
