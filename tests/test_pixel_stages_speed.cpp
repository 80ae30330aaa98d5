// The fast per-pixel stages of matcher v2 equal their scalar references (see
// test_matching_pixel_stages_speed.cpp for the random inputs) on a real pair: its cost volume,
// its mean-shift superpixels and the fill chain on the fused map, as run_pipeline.cpp runs them.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <filesystem>

#include "msstereo/preprocess.hpp"
#include "pixel_stages_parity.hpp"
#include "test_real_cases.hpp"

namespace {

using msstereo::CostVolume;
using namespace msstereo::test;

TEST(SpeedPixelStages, EqualsReferenceOnRealPair) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(MSSTEREO_DATA_DIR) / "xspectral-middlebury/teddy";
  msstereo::test::RealCase real;
  if (!msstereo::test::readRealCase(dir, real)) GTEST_SKIP() << "data missing: " << dir;
  cv::Mat rgb, nir, gray;
  cv::resize(real.rgb, rgb, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::resize(real.nir, nir, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U, 1.0 / 257);
  if (nir.depth() != CV_8U) nir.convertTo(nir, CV_8U, 1.0 / 257);
  if (nir.channels() == 3) cv::cvtColor(nir, nir, cv::COLOR_BGR2GRAY);
  cv::cvtColor(rgb, gray, cv::COLOR_BGR2GRAY);
  const auto lp = msstereo::localPattern(4, 1.8), ap = msstereo::areaPattern(7, 3.5);
  const cv::Mat er = msstereo::laplaceEdges(gray), en = msstereo::laplaceEdges(nir);
  CostVolume v = msstereo::prematchCosts(
      msstereo::computeDescriptors(er, lp), msstereo::computeDescriptors(er, ap),
      msstereo::computeDescriptors(en, lp), msstereo::computeDescriptors(en, ap), 40, 0.4, true);
  msstereo::aggregateCosts(v, 2, v);
  expectWinnersEqual(v, "teddy");

  const msstereo::PixelWinners win = msstereo::pixelWinners(v, true);
  FuseInputs in;
  in.winners = win;
  in.consistent = msstereo::leftRightConsistent(win, true, 1);
  in.sp = msstereo::meanShiftSuperpixels(rgb, msstereo::SegmentationConfig{});
  cv::RNG rng(8);
  for (int k = 0; k < in.sp.count; ++k) {
    in.fallback.disparity.push_back(static_cast<float>(rng.uniform(0.0, 40.0)));
    in.fallback.confidence.push_back(static_cast<float>(rng.uniform(0.0, 1.0)));
  }
  cv::Mat invalid = cv::Mat::zeros(rgb.size(), CV_8UC1);
  invalid.colRange(0, 7).setTo(255);
  expectFuseEqual(in, invalid, msstereo::PixelMatchConfig{}, "teddy");

  // The fill chain on the fused map with the occluded pixels emptied, as in run_pipeline.cpp.
  msstereo::FusedDisparity fused =
      msstereo::fuseDisparity(in.winners, in.consistent, in.sp, in.fallback, invalid, {});
  cv::Mat occluded = msstereo::occludedInOtherView(win, true, 1);
  occluded.setTo(0, fused.own);
  fused.disparity.setTo(kNaN, occluded);
  fused.confidence.setTo(kNaN, occluded);
  cv::Mat fillable;
  cv::bitwise_not(invalid, fillable);
  expectFillEqual(fused.disparity, fused.confidence, fillable, occluded, 50, 1.f, "teddy");
}

}  // namespace
