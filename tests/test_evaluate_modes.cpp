// Tests of the eval readers and modes beyond the dense scores: every disparity format, occlusion
// from a right-view ground truth, error maps, sparse point lists, class maps, and `msstereo eval`
// as a user runs it (tables, JSON, error messages and exit codes). Expected values are computed
// by hand in the comments.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"
#include "msstereo/visualize.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace msstereo;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

struct CliRun {
  int code = -1;
  std::string out, err;
};

class EvalModesTest : public test::TempDirTest {
 protected:
  CliRun eval(const std::vector<std::string>& args) const {
    std::string cmd = test::shellQuote(MSSTEREO_CLI) + " eval";
    for (const auto& a : args) cmd += " " + test::shellQuote(a);
    const std::string o = path("stdout.txt"), e = path("stderr.txt");
    cmd += " >" + test::shellQuote(o) + " 2>" + test::shellQuote(e);
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
    r.out = test::readText(o);
    r.err = test::readText(e);
    return r;
  }
  nlohmann::json evalJson(std::vector<std::string> args) const {
    args.push_back("--json");
    const CliRun r = eval(args);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  }
  void writeText(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
  }
};

bool sameMap(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const float u = a.at<float>(y, x), v = b.at<float>(y, x);
      if (!(std::isnan(u) && std::isnan(v)) && std::fabs(u - v) > 1e-6f) return false;
    }
  return true;
}

}  // namespace

// ---- readers -------------------------------------------------------------------------------

TEST_F(EvalModesTest, ReadsEveryFormatToTheSameMap) {
  // 2x3 map, one unknown pixel; values representable in every format.
  const cv::Mat expected = (cv::Mat_<float>(2, 3) << 1.5f, 2.25f, kNaN, 10, 0.5f, 63.75f);
  writePfm(path("d.pfm"), expected);
  writeFloatTiff(path("d.tif"), expected);
  writeDisparity16(path("d16.png"), expected);
  cv::Mat scaled8(2, 3, CV_8UC1);  // Middlebury style, scale 4 (0 = unknown)
  for (int i = 0; i < 6; ++i) {
    const float v = expected.at<float>(i / 3, i % 3);
    scaled8.at<std::uint8_t>(i / 3, i % 3) = std::isnan(v) ? 0 : std::uint8_t(std::lround(v * 4));
  }
  ASSERT_TRUE(cv::imwrite(path("d8.png"), scaled8));
  ASSERT_TRUE(cv::imwrite(path("d8.pgm"), scaled8));
  DisparityFileOptions by4;
  by4.scale = 4;
  EXPECT_TRUE(sameMap(readDisparityMap(path("d.pfm"), {}, "d"), expected));
  EXPECT_TRUE(sameMap(readDisparityMap(path("d.tif"), {}, "d"), expected));
  EXPECT_TRUE(sameMap(readDisparityMap(path("d16.png"), {}, "d"), expected));  // default / 256
  EXPECT_TRUE(sameMap(readDisparityMap(path("d8.png"), by4, "d"), expected));
  EXPECT_TRUE(sameMap(readDisparityMap(path("d8.pgm"), by4, "d"), expected));
  // An infinite value in a float TIFF is unknown too.
  cv::Mat with_inf = expected.clone();
  with_inf.at<float>(0, 2) = kInf;
  writeFloatTiff(path("inf.tif"), with_inf);
  EXPECT_TRUE(sameMap(readDisparityMap(path("inf.tif"), {}, "d"), expected));
}

TEST_F(EvalModesTest, NegatedTiffNeedsTheFlag) {
  const cv::Mat stored = (cv::Mat_<float>(1, 3) << -4.0f, -0.5f, kNaN);
  writeFloatTiff(path("neg.tif"), stored);
  try {
    readDisparityMap(path("neg.tif"), {}, "ground-truth file");
    FAIL() << "negative disparities accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path("neg.tif")), std::string::npos) << m;
    EXPECT_NE(m.find("--gt-negate"), std::string::npos) << m;
  }
  DisparityFileOptions neg;
  neg.negate = true;
  EXPECT_TRUE(sameMap(readDisparityMap(path("neg.tif"), neg, "gt"),
                      (cv::Mat_<float>(1, 3) << 4.0f, 0.5f, kNaN)));
  // Float zeros are real disparities unless zero_is_unknown says otherwise.
  writeFloatTiff(path("zero.tif"), (cv::Mat_<float>(1, 2) << 0.0f, 3.0f));
  EXPECT_TRUE(
      sameMap(readDisparityMap(path("zero.tif"), {}, "gt"), (cv::Mat_<float>(1, 2) << 0.0f, 3.0f)));
  DisparityFileOptions zero;
  zero.zero_is_unknown = true;
  EXPECT_TRUE(sameMap(readDisparityMap(path("zero.tif"), zero, "gt"),
                      (cv::Mat_<float>(1, 2) << kNaN, 3.0f)));
}

TEST_F(EvalModesTest, BadFilesNameTheFileAndTheProblem) {
  const auto expectError = [&](const std::string& file, const std::string& part) {
    try {
      readDisparityMap(file, {}, "disparity file");
      ADD_FAILURE() << file << " accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(file), std::string::npos) << m;
      EXPECT_NE(m.find(part), std::string::npos) << m;
    }
  };
  expectError(path("missing.pfm"), "missing.pfm");
  writeText("garbage.png", "not an image");
  expectError(path("garbage.png"), "garbage.png");
  ASSERT_TRUE(cv::imwrite(path("rgb.png"), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
  expectError(path("rgb.png"), "one channel");
  writeText("bad.pfm", "PF\n2 2\n-1\n");
  expectError(path("bad.pfm"), "bad.pfm");
}

// ---- occlusion, error map ------------------------------------------------------------------

TEST(EvalOcclusion, LeftRightCheckOfTwoGroundTruths) {
  // One row of 6. Left truth: 1 1 2 2 NaN 1. x - d: 0-1=-1 (outside), 1-1=0, 2-2=0, 3-2=1, -,
  // 5-1=4. Right truth: 1 5 7 7 1 9: right(0)=1 agrees with 1 (x=1) but not 2 (x=2); right(1)=5 vs
  // 2 disagrees; right(4)=1 agrees with 1 (x=5).
  const cv::Mat left = (cv::Mat_<float>(1, 6) << 1, 1, 2, 2, kNaN, 1);
  const cv::Mat right = (cv::Mat_<float>(1, 6) << 0.5f, 5, 7, 7, 1, 9);
  const cv::Mat v = nonOccludedFromRightView(left, right, 1.0);
  const std::uint8_t expected[] = {0, 255, 0, 0, 0, 255};
  for (int x = 0; x < 6; ++x) EXPECT_EQ(v.at<std::uint8_t>(0, x), expected[x]) << x;
  // A tolerance of 3 also accepts x = 2 (|0.5 - 2| = 1.5) and x = 3 (|5 - 2| = 3).
  const cv::Mat loose = nonOccludedFromRightView(left, right, 3.0);
  EXPECT_EQ(loose.at<std::uint8_t>(0, 2), 255);
  EXPECT_EQ(loose.at<std::uint8_t>(0, 3), 255);
  EXPECT_EQ(loose.at<std::uint8_t>(0, 0), 0);  // still outside the right image
}

TEST(EvalErrorMap, ColourBandsFollowTheThresholds) {
  const cv::Mat gt = (cv::Mat_<float>(1, 7) << 10, 10, 10, 10, 10, 10, kNaN);
  const cv::Mat est = (cv::Mat_<float>(1, 7) << 10.5f, 11, 12, 14, 14.5f, kNaN, 3);
  const cv::Mat m = renderErrorMap(est, gt);
  ASSERT_EQ(m.type(), CV_8UC3);
  const cv::Vec3b expected[] = {{0, 110, 0}, {0, 210, 0},   {0, 230, 230}, {0, 140, 255},
                                {0, 0, 230}, {255, 0, 255}, {0, 0, 0}};
  for (int x = 0; x < 7; ++x) EXPECT_EQ(m.at<cv::Vec3b>(0, x), expected[x]) << x;
}

// ---- sparse points -------------------------------------------------------------------------

TEST_F(EvalModesTest, PointListsScoredAtTheReferencePoint) {
  // DASC order: x1 y1 (NIR img1) x2 y2 (RGB img2); RGB is the reference and the left camera.
  writeText("gt.txt",
            "# comment\n"
            "2 1 5 1\n"  // ref (5,1), d = 5 - 2 = 3; estimate there 3.5 -> error 0.5
            "\n"
            "0 0 1.6 0.4 \n"  // ref (1.6,0.4) -> pixel (2,0), d = 1.6; estimate 4 -> error 2.4
            "1 2 3 2\n"       // ref (3,2), d = 2, no estimate -> missing
            "0 0 20 1\n");    // outside the 6x3 image
  const auto pts = readPointMatches(path("gt.txt"), false);
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_EQ(pts[0].reference, cv::Point2d(5, 1));
  EXPECT_EQ(pts[0].other, cv::Point2d(2, 1));
  cv::Mat est(3, 6, CV_32FC1, cv::Scalar(kNaN));
  est.at<float>(1, 5) = 3.5f;
  est.at<float>(0, 2) = 4.0f;
  const PointScores p = scorePointMatches(est, pts, true);
  EXPECT_EQ(p.outside, 1);
  EXPECT_EQ(p.scores.known, 3);
  EXPECT_EQ(p.scores.estimated, 2);
  EXPECT_NEAR(p.scores.bad05, 200.0 / 3, 1e-9);  // 2.4 and the missing one
  EXPECT_NEAR(p.scores.bad2, 200.0 / 3, 1e-9);
  EXPECT_NEAR(p.scores.bad4, 100.0 / 3, 1e-9);  // only the missing one
  EXPECT_NEAR(p.scores.mean_error, (0.5 + 2.4) / 2, 1e-5);
  EXPECT_NEAR(p.mean_abs_dy, (0 + 0.4 + 0) / 3, 1e-9);
  // The reference on the right flips the sign: d = 2 - 5 = -3 at (5,1) -> error 6.5.
  const PointScores r = scorePointMatches(est, pts, false);
  EXPECT_NEAR(r.scores.bad4, 100.0, 1e-9);

  // The same through the CLI, with the DASC order.
  writePfm(path("est.pfm"), est);
  const auto j = evalJson(
      {"--disparity", path("est.pfm"), "--points", path("gt.txt"), "--points-reference", "second"});
  EXPECT_EQ(j["points"]["known"], 3);
  EXPECT_EQ(j["points"]["outside"], 1);
  EXPECT_NEAR(j["points"]["bad2"].get<double>(), 200.0 / 3, 1e-9);

  writeText("bad.txt", "1 2 3 4\n1 2 3\n");
  const CliRun bad = eval({"--disparity", path("est.pfm"), "--points", path("bad.txt")});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("line 2"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find(path("bad.txt")), std::string::npos) << bad.err;
}

// ---- classes -------------------------------------------------------------------------------

TEST(EvalClasses, HandComputedIouPrecisionRecall) {
  // 8 pixels. labels: V V V N N N S U ; predicted: V V N N V U S V
  const cv::Mat labels = (cv::Mat_<std::uint8_t>(1, 8) << 1, 1, 1, 2, 2, 2, 3, 0);
  const cv::Mat pred = (cv::Mat_<std::uint8_t>(1, 8) << 1, 1, 2, 2, 1, 0, 3, 1);
  const ClassScores s = scoreClasses(pred, labels);
  EXPECT_EQ(s.labelled, 7);                  // the unlabelled last pixel is not scored
  EXPECT_EQ(s.classified, 6);                // pixel 5 unknown
  EXPECT_NEAR(s.accuracy, 400.0 / 7, 1e-9);  // 0, 1, 3, 6
  // vegetation: truth 3, predicted 3 (0, 1, 4), both 2 -> IoU 2/4, precision 2/3, recall 2/3
  EXPECT_EQ(s.vegetation.truth, 3);
  EXPECT_EQ(s.vegetation.predicted, 3);
  EXPECT_NEAR(s.vegetation.iou, 50.0, 1e-9);
  EXPECT_NEAR(s.vegetation.precision, 200.0 / 3, 1e-9);
  EXPECT_NEAR(s.vegetation.recall, 200.0 / 3, 1e-9);
  // non-vegetation: truth 3 (3, 4, 5), predicted 2 (2, 3), both 1 -> IoU 1/4, P 1/2, R 1/3
  EXPECT_NEAR(s.non_vegetation.iou, 25.0, 1e-9);
  EXPECT_NEAR(s.non_vegetation.precision, 50.0, 1e-9);
  EXPECT_NEAR(s.non_vegetation.recall, 100.0 / 3, 1e-9);
  EXPECT_NEAR(s.sky.iou, 100.0, 1e-9);
}

TEST_F(EvalModesTest, ClassMapsFromEveryForm) {
  const cv::Mat classes = (cv::Mat_<std::uint8_t>(2, 4) << 1, 2, 3, 0, 2, 2, 1, 1);
  // The rendered classes.png with its legend strip.
  writeImageAtomic(path("classes.png"), renderClasses(classes));
  const cv::Mat decoded = readClassMap(path("classes.png"), "c", classes.size());
  EXPECT_EQ(cv::countNonZero(decoded != classes), 0);
  // Raw PixelClass values.
  ASSERT_TRUE(cv::imwrite(path("raw.png"), classes));
  EXPECT_EQ(cv::countNonZero(readClassMap(path("raw.png"), "c") != classes), 0);
  // A 0/255 vegetation mask: 255 -> vegetation, 0 -> non-vegetation.
  const cv::Mat mask = (cv::Mat_<std::uint8_t>(1, 3) << 255, 0, 255);
  ASSERT_TRUE(cv::imwrite(path("mask.png"), mask));
  const cv::Mat m = readClassMap(path("mask.png"), "c");
  EXPECT_EQ(m.at<std::uint8_t>(0, 0), kClassVegetation);
  EXPECT_EQ(m.at<std::uint8_t>(0, 1), kClassNonVegetation);
  // Anything else is refused with the file named.
  ASSERT_TRUE(cv::imwrite(path("odd.png"), cv::Mat((cv::Mat_<std::uint8_t>(1, 2) << 7, 255))));
  EXPECT_THROW(readClassMap(path("odd.png"), "label file"), InputError);
  ASSERT_TRUE(cv::imwrite(path("colour.png"), cv::Mat(2, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
  try {
    readClassMap(path("colour.png"), "class file", classes.size());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path("colour.png")), std::string::npos) << e.what();
  }

  // CLI: the rendered prediction against raw labels (all correct but pixel 3, unknown label).
  const auto j = evalJson({"--classes", path("classes.png"), "--labels", path("raw.png")});
  EXPECT_EQ(j["classes"]["labelled"], 7);
  EXPECT_NEAR(j["classes"]["accuracy"].get<double>(), 100.0, 1e-9);
  EXPECT_NEAR(j["classes"]["vegetation"]["iou"].get<double>(), 100.0, 1e-9);
  const CliRun table = eval({"--classes", path("classes.png"), "--labels", path("raw.png")});
  EXPECT_EQ(table.code, 0);
  EXPECT_NE(table.out.find("vegetation"), std::string::npos) << table.out;
}

// ---- the command ---------------------------------------------------------------------------

TEST_F(EvalModesTest, NonOccludedThinMaskAndErrorImage) {
  // 2x4. gt 4 everywhere but (0,3) unknown. est errors: row 0: 0, 3, missing, -; row 1: 0 0 0 5.
  cv::Mat gt(2, 4, CV_32FC1, cv::Scalar(4.0f));
  gt.at<float>(0, 3) = kNaN;
  const cv::Mat est = (cv::Mat_<float>(2, 4) << 4, 7, kNaN, 4, 4, 4, 4, 9);
  writePfm(path("gt.pfm"), gt);
  writePfm(path("est.pfm"), est);
  // Occlusion: column 1 and (1,3) occluded (0), the rest 255.
  cv::Mat occ(2, 4, CV_8UC1, cv::Scalar(255));
  occ.col(1).setTo(0);
  occ.at<std::uint8_t>(1, 3) = 0;
  ASSERT_TRUE(cv::imwrite(path("occ.png"), occ));
  cv::Mat thin(2, 4, CV_8UC1, cv::Scalar(0));
  thin.at<std::uint8_t>(0, 1) = 255;  // error 3: miss
  thin.at<std::uint8_t>(0, 2) = 255;  // missing: miss
  thin.at<std::uint8_t>(1, 0) = 255;  // hit
  thin.at<std::uint8_t>(0, 3) = 255;  // unknown truth: not counted
  ASSERT_TRUE(cv::imwrite(path("thin.png"), thin));
  const auto j = evalJson({"--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--occlusion",
                           path("occ.png"), "--thin-mask", path("thin.png"), "--max-error-image",
                           path("err.png")});
  // all: 7 known; bad-2: 7, missing, 9 -> 3/7
  EXPECT_EQ(j["all"]["known"], 7);
  EXPECT_NEAR(j["bad2"].get<double>(), 300.0 / 7, 1e-9);
  // non-occluded: (0,0) (0,2) (1,0) (1,2): 1 missing -> 25 %
  EXPECT_EQ(j["nonocc"]["known"], 4);
  EXPECT_NEAR(j["nonocc"]["bad2"].get<double>(), 25.0, 1e-9);
  EXPECT_EQ(j["thin"]["pixels"], 3);
  EXPECT_NEAR(j["thin"]["within_2px"].get<double>(), 100.0 / 3, 1e-9);
  const cv::Mat err = cv::imread(path("err.png"), cv::IMREAD_COLOR);
  ASSERT_EQ(err.size(), est.size());
  EXPECT_EQ(err.at<cv::Vec3b>(0, 2), cv::Vec3b(255, 0, 255));
  EXPECT_EQ(err.at<cv::Vec3b>(1, 3), cv::Vec3b(0, 0, 230));

  // Table output has both rows.
  const CliRun t = eval(
      {"--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--occlusion", path("occ.png")});
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("non-occluded"), std::string::npos) << t.out;
}

TEST_F(EvalModesTest, RightViewGroundTruthGivesTheNonOccludedPixels) {
  // Same row as EvalOcclusion: visible pixels are x = 1 and x = 5; estimate wrong at x = 2.
  const cv::Mat left = (cv::Mat_<float>(1, 6) << 1, 1, 2, 2, kNaN, 1);
  const cv::Mat right = (cv::Mat_<float>(1, 6) << 0.5f, 5, 7, 7, 1, 9);
  const cv::Mat est = (cv::Mat_<float>(1, 6) << 1, 1, 9, 2, 2, 1);
  writeFloatTiff(path("l.tif"), -left);  // stored negated, as middlebury/cones-lr
  writeFloatTiff(path("r.tif"), -right);
  writePfm(path("est.pfm"), est);
  const auto j = evalJson({"--disparity", path("est.pfm"), "--gt", path("l.tif"), "--gt-right",
                           path("r.tif"), "--gt-negate"});
  EXPECT_EQ(j["all"]["known"], 5);
  EXPECT_NEAR(j["all"]["bad2"].get<double>(), 20.0, 1e-9);
  EXPECT_EQ(j["nonocc"]["known"], 2);
  EXPECT_NEAR(j["nonocc"]["bad2"].get<double>(), 0.0, 1e-9);
}

TEST_F(EvalModesTest, UsageErrorsExitWithTwo) {
  writePfm(path("est.pfm"), cv::Mat(2, 2, CV_32FC1, cv::Scalar(1.0f)));
  writePfm(path("gt3.pfm"), cv::Mat(3, 2, CV_32FC1, cv::Scalar(1.0f)));
  ASSERT_TRUE(cv::imwrite(path("mask3.png"), cv::Mat(3, 2, CV_8UC1, cv::Scalar(1))));
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  } cases[] = {
      {{"--disparity", path("est.pfm")}, "nothing to score"},
      {{"--disparity", path("est.pfm"), "--gt", path("gt3.pfm")}, "differ in size"},
      {{"--disparity", path("est.pfm"), "--gt", path("est.pfm"), "--mask", path("mask3.png")},
       path("mask3.png")},
      {{"--disparity", path("est.pfm"), "--gt", path("est.pfm"), "--occlusion", path("nope.png")},
       path("nope.png")},
      {{"--disparity", path("est.pfm"), "--gt", path("est.pfm"), "--gt-scale", "0"}, "--gt-scale"},
      {{"--disparity", path("est.pfm"), "--points", path("est.pfm"), "--points-reference", "x"},
       "--points-reference"},
      {{"--classes", path("est.pfm")}, "--labels"},
      {{"--disparity", path("est.pfm"), "--mask", path("mask3.png")}, "needs --gt"},
  };
  for (const Case& c : cases) {
    const CliRun r = eval(c.args);
    EXPECT_EQ(r.code, 2) << c.needle << ": " << r.out;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
  }
}

// ---- real data -----------------------------------------------------------------------------

TEST_F(EvalModesTest, ConesLrGroundTruthsAgreeWithTheOcclusionMask) {
  // Middlebury cones as packaged by the Pandora tests: float TIFFs with 0 = unknown (positive
  // values here, although data/MANIFEST.md calls them negative) and an occlusion mask.
  const fs::path dir = fs::path(MSSTEREO_DATA_DIR) / "middlebury/cones-lr";
  ASSERT_TRUE(fs::exists(dir / "disp_left.tif")) << dir << " missing";
  DisparityFileOptions zero;
  zero.zero_is_unknown = true;
  const cv::Mat l = readDisparityMap((dir / "disp_left.tif").string(), zero, "gt");
  const cv::Mat r = readDisparityMap((dir / "disp_right.tif").string(), zero, "gt");
  EXPECT_EQ(cv::countNonZero(l == l), 450 * 375 - 5429);  // the zeros (left band) are unknown
  ASSERT_EQ(l.size(), cv::Size(450, 375));
  double lo, hi;
  cv::minMaxIdx(l, &lo, &hi, nullptr, nullptr, l == l);
  EXPECT_GT(hi, 40.0);  // cones reaches about 55 px
  EXPECT_LT(hi, 70.0);
  const cv::Mat derived = nonOccludedFromRightView(l, r, 1.0);
  cv::Mat occ = cv::imread((dir / "occlusion.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(occ.size(), l.size());
  const double agree = 100.0 * cv::countNonZero(derived == (occ == 255)) / double(l.total());
  const double visible = 100.0 * cv::countNonZero(derived) / double(l.total());
  EXPECT_GT(agree, 95.0) << "derived and packaged occlusion masks disagree";
  EXPECT_GT(visible, 80.0);
  EXPECT_LT(visible, 99.0);  // cones has occlusions at every object border
}
