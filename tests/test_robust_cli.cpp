// Robustness of the command line (issue 12): no plausible wrong answer with exit 0, no hang on a
// pipe or a device, nothing of an earlier run lost by a failed one. Each test is named after the
// defect it guards; the item number is in the comment above it.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <algorithm>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "msstereo/calibration.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"
#include "msstereo/scene.hpp"
#include "test_robust_support.hpp"

namespace fs = std::filesystem;

namespace {

class RobustCli : public msstereo::test::RobustTest {
 protected:
  void writeDisparity(const std::string& name, float value, int w = 32, int h = 24) const {
    msstereo::writePfm(path(name), cv::Mat(h, w, CV_32FC1, cv::Scalar(value)));
  }
};

// Item 3: a ground truth without one known pixel gave "bad2 0.0", a perfect score.
TEST_F(RobustCli, EvalWithNoKnownGroundTruthIsAnError) {
  writeDisparity("est.pfm", 5.0f);
  writeDisparity("gt_inf.pfm", std::numeric_limits<float>::infinity());
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt_inf.pfm")}),
              {path("gt_inf.pfm"), "no pixel"});
  ASSERT_TRUE(cv::imwrite(path("gt0.png"), cv::Mat(24, 32, CV_16UC1, cv::Scalar(0))));
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt0.png")}),
              {path("gt0.png")});
  writeDisparity("gt.pfm", 5.0f);
  ASSERT_TRUE(cv::imwrite(path("mask0.png"), cv::Mat(24, 32, CV_8UC1, cv::Scalar(0))));
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--mask",
                   path("mask0.png")}),
              {path("mask0.png")});
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--nonocc",
                   path("mask0.png")}),
              {"non-occlusion"});
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--thin-mask",
                   path("mask0.png")}),
              {path("mask0.png")});
  writeText("far.txt", "1000 1000 995 1000\n-5 3 -9 3\n");
  expectError(run({"eval", "--disparity", path("est.pfm"), "--points", path("far.txt")}),
              {path("far.txt"), "outside"});
  // The same files with one known pixel score normally.
  const auto ok = run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--json"});
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ok.out).at("all").at("known").get<long>(), 32 * 24);
}

// Item 18: eval wrote --max-error-image before it found the points file bad.
TEST_F(RobustCli, EvalWritesNothingWhenALaterInputIsBad) {
  writeDisparity("est.pfm", 5.0f);
  writeDisparity("gt.pfm", 5.0f);
  writeText("garbage.txt", "not numbers\n");
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"),
                   "--max-error-image", path("e.png"), "--points", path("garbage.txt")}),
              {path("garbage.txt")});
  EXPECT_FALSE(fs::exists(path("e.png")));
}

// Item 21: options that do nothing without their mode, and values outside their set.
TEST_F(RobustCli, EvalRefusesStrayPointOptionsAndBadValues) {
  writeDisparity("est.pfm", 5.0f);
  writeDisparity("gt.pfm", 5.0f);
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"),
                   "--points-reference", "third"}),
              {"--points-reference"});
  expectError(
      run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--rgb-side", "up"}),
      {"--rgb-side"});
  // PFM errors of --gt call the file a ground truth, not a disparity file.
  writeText("bad.pfm", "P5\n");
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("bad.pfm")}),
              {"ground-truth file '" + path("bad.pfm")});
}

// Item 10: synth writes nonocc.png (255 = visible in both views, the name's meaning); eval takes
// it as --nonocc, and the complement only when it is named --occluded.
TEST_F(RobustCli, OcclusionMasksHaveOneMeaningPerName) {
  const auto s = run(
      {"synth", "--scene", "post-hedge", "--out", path("s"), "--width", "96", "--height", "64"});
  ASSERT_EQ(s.code, 0) << s.err;
  ASSERT_TRUE(fs::exists(path("s/nonocc.png")));
  EXPECT_FALSE(fs::exists(path("s/occlusion.png")));
  const cv::Mat nonocc = cv::imread(path("s/nonocc.png"), cv::IMREAD_GRAYSCALE);
  const cv::Mat gt = msstereo::readPfm(path("s/gt.pfm"));
  // The rod and post hide ground behind them: some known pixels are occluded, most are visible.
  long known = 0, visible = 0;
  for (int y = 0; y < gt.rows; ++y)
    for (int x = 0; x < gt.cols; ++x)
      if (std::isfinite(gt.at<float>(y, x))) ++known, visible += nonocc.at<uchar>(y, x) == 255;
  ASSERT_GT(known, 0);
  EXPECT_GT(visible, known / 2);
  EXPECT_LT(visible, known);
  cv::Mat occluded = 255 - nonocc;
  ASSERT_TRUE(cv::imwrite(path("occluded.png"), occluded));
  const auto a = run({"eval", "--disparity", path("s/gt.pfm"), "--gt", path("s/gt.pfm"), "--nonocc",
                      path("s/nonocc.png"), "--json"});
  const auto b = run({"eval", "--disparity", path("s/gt.pfm"), "--gt", path("s/gt.pfm"),
                      "--occluded", path("occluded.png"), "--json"});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(a.out).at("nonocc").at("known"),
            nlohmann::json::parse(b.out).at("nonocc").at("known"));
  EXPECT_EQ(nlohmann::json::parse(a.out).at("nonocc").at("known").get<long>(), visible);
}

// Item 5: principal point and focal / baseline outside anything a camera has.
TEST_F(RobustCli, GeometryOutsideSaneRangesIsRefused) {
  writePair();
  for (const auto& [option, value] :
       std::vector<std::pair<std::string, std::string>>{{"--cx", "-0.5"},
                                                        {"--cx", "1e30"},
                                                        {"--cy", "64"},
                                                        {"--focal", "1e308"},
                                                        {"--focal", "1e-300"},
                                                        {"--baseline", "1e308"},
                                                        {"--baseline", "1e-300"}}) {
    auto args = processArgs();
    if (option == "--focal" || option == "--baseline") {
      const auto at = std::find(args.begin(), args.end(), option);
      *(at + 1) = value;
    } else {
      args.insert(args.end(), {option, value});
    }
    SCOPED_TRACE(option + " " + value);
    expectError(run(args), {option == "--cy" ? "--cx/--cy" : option});
    EXPECT_FALSE(fs::exists(path("out")));
  }
  const auto ok = run(processArgs({"--cx", "0", "--cy", "63"}));
  EXPECT_EQ(ok.code, 0) << ok.err;
}

// Item 7: a max disparity or an image size that leaves nothing to match gave 0 valid pixels.
TEST_F(RobustCli, NothingToMatchIsAnErrorAndLittleAWarning) {
  writePair();
  // The paper's superpixel path keeps its no-overlap band of max-disparity columns; matcher v2
  // (the default) has none, its left-right check rejects what falls outside the NIR image.
  {
    std::ofstream f(path("paper.yaml"));
    f << "pixel:\n  enabled: false\n";
  }
  auto args = processArgs({"--config", path("paper.yaml")});
  args[args.size() - 4] = "95";  // --max-disparity on a 96-wide image
  expectError(run(args), {"96"});
  for (const cv::Size size : {cv::Size(2, 2), cv::Size(1, 40), cv::Size(8, 8)}) {
    writePair(size.width, size.height, 0);
    auto small = processArgs();
    small[small.size() - 2] = "1";
    SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height));
    const auto r = run(small);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_FALSE(fs::exists(path("out")));
  }
  writePair(96, 64, 4);
  args = processArgs({"--config", path("paper.yaml")});
  args[args.size() - 4] = "70";
  args.erase(std::find(args.begin(), args.end(), "--quiet"));  // the warning is for the user
  const auto warned = run(args);
  EXPECT_EQ(warned.code, 0) << warned.err;
  EXPECT_NE(warned.err.find("warning"), std::string::npos) << warned.err;
}

// Item 7: PCL's and TBB's own warnings came through --quiet; TBB warned for every thread asked
// beyond the cores ("The number of workers is currently limited to ...").
TEST_F(RobustCli, QuietPrintsNothingOnSuccess) {
  writePair();
  for (const char* threads : {"0", "1024"}) {
    SCOPED_TRACE(std::string("--threads ") + threads);
    const auto r = run(processArgs({"--threads", threads}));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, "");
  }
}

// Items 11, 13: thread counts and repeats without bound.
TEST_F(RobustCli, ThreadsAndRepeatAreBounded) {
  writePair();
  expectError(run(processArgs({"--threads", "65537"})), {"threads"});
  expectError(run(processArgs({"--threads", "1000000000"})), {"threads"});
  expectError(run(processArgs({"--repeat", "1000000000"})), {"--repeat"});
  EXPECT_FALSE(fs::exists(path("out")));
}

// Item 15: a FIFO as an input blocked forever; a .pfm linked to /dev/zero read without limit.
TEST_F(RobustCli, PipesAndDevicesAreRefusedNotRead) {
  writePair();
  ASSERT_EQ(::mkfifo(path("fifo.png").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(path("fifo.yaml").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(path("fifo.pfm").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(path("fifo.txt").c_str(), 0600), 0);
  fs::create_symlink("/dev/zero", path("zero.pfm"));
  auto args = processArgs();
  args[2] = path("fifo.png");
  expectError(run(args, 30), {path("fifo.png"), "regular"});
  expectError(run(processArgs({"--config", path("fifo.yaml")}), 30), {path("fifo.yaml")});
  expectError(run({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out",
                   path("out"), "--calib", path("fifo.yaml"), "--quiet"},
                  30),
              {path("fifo.yaml"), "regular"});
  writeDisparity("est.pfm", 1.0f);
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("fifo.pfm")}, 30),
              {path("fifo.pfm")});
  expectError(run({"eval", "--disparity", path("est.pfm"), "--gt", path("zero.pfm")}, 30),
              {path("zero.pfm")});
  expectError(run({"eval", "--disparity", path("est.pfm"), "--points", path("fifo.txt")}, 30),
              {path("fifo.txt"), "regular"});
}

// Item 15: a PFM is read no further than its header says.
TEST_F(RobustCli, PfmIsReadOnlyAsFarAsItsHeaderSays) {
  writeDisparity("d.pfm", 3.0f, 5, 4);
  std::string bytes = msstereo::test::readText(path("d.pfm"));
  bytes += std::string(1 << 20, 'x');  // trailing bytes are not pixels
  writeText("long.pfm", bytes);
  const cv::Mat m = msstereo::readPfm(path("long.pfm"));
  ASSERT_EQ(m.size(), cv::Size(5, 4));
  EXPECT_EQ(m.at<float>(3, 4), 3.0f);
  writeText("huge.pfm", "Pf\n1048576 1048576\n-1\n" + std::string(64, '\0'));
  EXPECT_THROW(msstereo::readPfm(path("huge.pfm")), msstereo::InputError);
}

// Item 16: a failed process into a folder with an earlier run changed or deleted its files.
TEST_F(RobustCli, FailedProcessLeavesEarlierRunExactlyAsItWas) {
  writePair();
  ASSERT_EQ(run(processArgs()).code, 0);
  writeText("out/notes.txt", "mine");
  fs::remove(path("out/cloud_classified.pcd"));
  fs::create_directory(path("out/cloud_classified.pcd"));  // cannot be replaced by a file
  const auto before = snapshot(path("out"));
  auto args = processArgs({"--repeat", "2"});
  expectError(run(args), {"cloud_classified.pcd"});
  EXPECT_EQ(snapshot(path("out")), before);
  // A successful rerun replaces our files only.
  fs::remove(path("out/cloud_classified.pcd"));
  ASSERT_EQ(run(args).code, 0);
  EXPECT_EQ(msstereo::test::readText(path("out/notes.txt")), "mine");
  EXPECT_EQ(nlohmann::json::parse(msstereo::test::readText(path("out/report.json")))
                .at("repeat")
                .get<int>(),
            2);
}

// Item 16 at the library level: a writer that fails half-way leaves the folder as it was.
TEST_F(RobustCli, WriteFileSetIsAllOrNothing) {
  fs::create_directories(path("d"));
  writeText("d/a.txt", "old a");
  writeText("d/stale.txt", "old stale");
  const auto before = snapshot(path("d"));
  const auto text = [](const std::string& t) {
    return [t](const std::string& p) { msstereo::writeTextAtomic(p, t); };
  };
  EXPECT_THROW(msstereo::writeFileSet(
                   path("d"),
                   {{"a.txt", text("new a")},
                    {"b.txt", text("new b")},
                    {"c.txt", [](const std::string&) { throw msstereo::InputError("disk full"); }}},
                   {"stale.txt"}),
               msstereo::InputError);
  EXPECT_EQ(snapshot(path("d")), before);
  msstereo::writeFileSet(path("d"), {{"a.txt", text("new a")}, {"b.txt", text("new b")}},
                         {"stale.txt"});
  const auto after = snapshot(path("d"));
  EXPECT_EQ(after, (std::map<std::string, std::string>{{"a.txt", "new a"}, {"b.txt", "new b"}}));
  // A failure in a folder this call created removes the folder again.
  EXPECT_THROW(
      msstereo::writeFileSet(path("new"),
                             {{"x", [](const std::string&) { throw msstereo::InputError("no"); }}}),
      msstereo::InputError);
  EXPECT_FALSE(fs::exists(path("new")));
}

// Item 17: synth left rgb.png and nir.png after failing on gt.pfm, and mixed two scenes.
TEST_F(RobustCli, SynthWritesAllFilesOrNone) {
  const std::vector<std::string> small = {"--width", "64", "--height", "48"};
  auto args = std::vector<std::string>{"synth", "--scene", "post-hedge", "--out", path("s")};
  args.insert(args.end(), small.begin(), small.end());
  fs::create_directories(path("s/gt.pfm"));
  expectError(run(args), {"gt.pfm"});
  EXPECT_EQ(snapshot(path("s")), (std::map<std::string, std::string>{{"gt.pfm", "<folder>"}}));
  fs::remove(path("s/gt.pfm"));
  writeText("s/occlusion.png", "an older scene's mask");  // the old name, opposite meaning
  ASSERT_EQ(run(args).code, 0);
  EXPECT_FALSE(fs::exists(path("s/occlusion.png")));
  for (const auto& n : msstereo::sceneFileNames()) EXPECT_TRUE(fs::exists(path("s/" + n))) << n;
}

// Item 18: demo parsed --threads after rendering and writing ten files.
TEST_F(RobustCli, DemoChecksOptionsBeforeRendering) {
  expectError(run({"demo", "--out", path("demo"), "--threads", "-1"}), {"threads"});
  expectError(run({"demo", "--out", path("demo"), "--threads", "100000"}), {"threads"});  // item 11
  EXPECT_FALSE(fs::exists(path("demo")));
}

// Item 21: smaller ones.
TEST_F(RobustCli, DuplicateOptionsAndStrayArgumentsAreErrors) {
  writePair();
  expectError(run(processArgs({"--max-disparity", "8"})), {"--max-disparity", "more than once"});
  expectError(run(processArgs({"--quiet"})), {"--quiet"});
  expectError(run({"version", "--bogus"}), {"--bogus"});
  // A seed the scene files accept is accepted on the command line too.
  const auto s = run({"synth", "--scene", "post-hedge", "--out", path("s"), "--width", "32",
                      "--height", "24", "--seed", "4294967295"});
  EXPECT_EQ(s.code, 0) << s.err;
  expectError(run({"synth", "--scene", "post-hedge", "--out", path("s2"), "--seed", "4294967296"}),
              {"--seed"});
}

// Item 2 (the card part): synth's rig has a gray card over the top rows; synth, process --calib,
// eval --classes found no sky at all with default settings, since the sky flood starts below
// exclusion.gray_card_rows (default 0) and the card covered the top. The calibration now carries
// the card band.
// At 640 px: at 320 px the sky mask's texture test (on the quarter-size image, 80 px wide) reads
// the sky's smooth brightening as texture and finds 11 % sky IoU there, a known limit of the sky
// mask at small sizes (75 % at 640 px, 89 % at 1280 px) that this card test is not about.
TEST_F(RobustCli, GrayCardBandTravelsWithTheCalibration) {
  ASSERT_EQ(run({"synth", "--scene", "post-hedge", "--out", path("s"), "--width", "640"}).code, 0);
  const msstereo::StereoCalibration calib = msstereo::loadStereoCalibration(path("s/calib.yaml"));
  ASSERT_GT(calib.gray_card_rows, 0);
  const auto p =
      run({"process", "--rgb", path("s/rgb.png"), "--nir", path("s/nir.png"), "--out", path("out"),
           "--calib", path("s/calib.yaml"), "--max-disparity", "64", "--quiet"});
  ASSERT_EQ(p.code, 0) << p.err;
  const auto report = nlohmann::json::parse(msstereo::test::readText(path("out/report.json")));
  EXPECT_EQ(report.at("parameters").at("exclusion").at("gray_card_rows").get<int>(),
            calib.gray_card_rows);
  const auto e = run({"eval", "--classes", path("out/classes.png"), "--labels",
                      path("s/gt_classes.png"), "--json"});
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_GT(nlohmann::json::parse(e.out).at("classes").at("sky").at("iou").get<double>(), 50.0)
      << e.out;
}

// Item 1: --save-rectified writes the two views as matched; a later run without it removes them.
TEST_F(RobustCli, SaveRectifiedWritesTheMatchedViews) {
  writePair();
  ASSERT_EQ(run(processArgs({"--save-rectified"})).code, 0);
  const cv::Mat rgb = cv::imread(path("out/rectified_rgb.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat nir = cv::imread(path("out/rectified_nir.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(rgb.empty());
  EXPECT_EQ(rgb.channels(), 3);
  EXPECT_EQ(nir.channels(), 1);
  // --rectified: the views are the inputs themselves.
  EXPECT_EQ(cv::norm(rgb, cv::imread(path("rgb.png"), cv::IMREAD_UNCHANGED), cv::NORM_INF), 0);
  ASSERT_EQ(run(processArgs()).code, 0);
  EXPECT_FALSE(fs::exists(path("out/rectified_rgb.png")));
}

}  // namespace
