// The default matcher on every scored case of ../shared/data, scored the way
// ../shared/tools/dev_suite.sh scores it (xspectral-middlebury: bad-2 over all known pixels;
// xspectral-warped: bad-2 over the non-occluded pixels, and the thin posts' share within 2 px,
// a missing estimate counting as a miss). Floors: the means measured on 2026-12-25 with the depth
// edges snapped onto colour edges (Middlebury 23.8 %, warped 9.7 %, thin 90.1 %; 24.6 / 10.1 /
// 90.1 without, 27.5 / 10.2 / 87.8 with the gray image alone before the colour model) with a
// margin of 0.3-0.5 points, so that a change that loses accuracy on the whole set fails here, not
// only in the dev suite; the warped floor is issue 11's target (10 %).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "msstereo/evaluate.hpp"
#include "msstereo/pipeline.hpp"
#include "test_real_cases.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kData = MSSTEREO_DATA_DIR;

using msstereo::test::maxDisparityOf;

struct Scores {
  double bad2 = 0, thin = -1;
};

Scores scoreCase(const fs::path& dir) {
  msstereo::test::RealCase real;
  EXPECT_TRUE(msstereo::test::readRealCase(dir, real)) << dir;
  const cv::Mat &gt = real.gt, &mask = real.nonocc;
  msstereo::Config config;
  config.max_disparity = maxDisparityOf(dir);
  EXPECT_GT(config.max_disparity, 0) << dir / "meta.txt";
  const msstereo::PipelineResult r = msstereo::runPipeline(real.rgb, real.nir, config, true);
  Scores s;
  s.bad2 = msstereo::scoreDisparity(r.disparity, gt, mask).bad2;
  if (fs::exists(dir / "thin_mask.png")) {
    const cv::Mat thin = cv::imread((dir / "thin_mask.png").string(), cv::IMREAD_GRAYSCALE);
    s.thin = 100.0 - msstereo::scoreDisparity(r.disparity, gt, thin).bad2;
  }
  return s;
}

std::vector<fs::path> casesOf(const fs::path& group) {
  std::vector<fs::path> cases;
  for (const auto& entry : fs::directory_iterator(group))
    if (fs::exists(entry.path() / "gt.pfm")) cases.push_back(entry.path());
  std::sort(cases.begin(), cases.end());
  return cases;
}

Scores scoreAndPrint(const fs::path& dir) {
  const Scores s = scoreCase(dir);
  std::printf("%-12s bad-2 %5.1f %%  thin %5.1f %%\n", dir.filename().c_str(), s.bad2, s.thin);
  return s;
}

}  // namespace

TEST(MatcherFloorsRealData, MiddleburyMeanBad2) {
  const fs::path group = kData / "xspectral-middlebury";
  if (!fs::exists(group)) GTEST_SKIP() << "data missing: " << group;
  const std::vector<fs::path> cases = casesOf(group);
  ASSERT_EQ(cases.size(), 8u) << group;
  double bad2 = 0;
  for (const fs::path& c : cases) bad2 += scoreAndPrint(c).bad2 / cases.size();
  RecordProperty("mean_bad2", std::to_string(bad2));
  EXPECT_LE(bad2, 24.1);
}

TEST(MatcherFloorsRealData, WarpedMeanBad2AndThinPosts) {
  const fs::path group = kData / "xspectral-warped";
  if (!fs::exists(group)) GTEST_SKIP() << "data missing: " << group;
  const std::vector<fs::path> cases = casesOf(group);
  ASSERT_EQ(cases.size(), 5u) << group;
  double bad2 = 0, thin = 0;
  for (const fs::path& c : cases) {
    const Scores s = scoreAndPrint(c);
    ASSERT_GE(s.thin, 0) << c << " has no thin_mask.png";
    bad2 += s.bad2 / cases.size();
    thin += s.thin / cases.size();
  }
  RecordProperty("mean_bad2", std::to_string(bad2));
  RecordProperty("mean_thin", std::to_string(thin));
  EXPECT_LE(bad2, 10.0);
  EXPECT_GE(thin, 89.6);
}
