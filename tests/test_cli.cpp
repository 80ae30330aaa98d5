// Tests of the `msstereo` executable as a user runs it: exit codes, messages that name the
// offending file or option, and no output (not even temporaries) when the input is bad.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include "test_support.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <vector>

#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/outputs.hpp"

namespace fs = std::filesystem;

using msstereo::test::shellQuote;

using msstereo::test::readText;

namespace {

constexpr int kWidth = 96;
constexpr int kHeight = 64;
constexpr int kShift = 4;  // disparity of the synthetic pair

struct CliRun {
  int code = -1;  ///< exit status, or -1 when the process did not exit normally
  std::string out, err;
};

// A textured colour image and the matching NIR view in gray, a rectified stereo pair with
// disparity kShift everywhere. With `rgb_left` the NIR view is the right camera (the matching
// NIR pixel of RGB pixel x is x - kShift), otherwise the left one (x + kShift).
void makePair(cv::Mat& rgb, cv::Mat& nir, int width = kWidth, int height = kHeight,
              bool rgb_left = true) {
  cv::RNG rng(12345);
  const int w = width + kShift;
  cv::Mat coarse((height + 3) / 4, (w + 3) / 4, CV_8UC3), fine(height, w, CV_8UC3), scene;
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::resize(coarse, scene, cv::Size(w, height), 0, 0, cv::INTER_CUBIC);
  rng.fill(fine, cv::RNG::UNIFORM, 0, 24);
  scene += fine;
  cv::Mat gray;
  cv::cvtColor(scene, gray, cv::COLOR_BGR2GRAY);
  // scene column c is seen at x = c by the left camera and at x = c - kShift by the right one.
  const cv::Rect left_view(0, 0, width, height), right_view(kShift, 0, width, height);
  rgb = scene(rgb_left ? left_view : right_view).clone();
  nir = gray(rgb_left ? right_view : left_view).clone();
}

// Median of the finite values of a disparity map and their share in percent.
double finiteMedian(const cv::Mat& d, double* finite_pct = nullptr) {
  std::vector<float> v;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      if (std::isfinite(d.at<float>(y, x))) v.push_back(d.at<float>(y, x));
  if (finite_pct) *finite_pct = d.total() ? 100.0 * v.size() / d.total() : 0.0;
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

class CliTest : public msstereo::test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    out_ = (dir_ / "out").string();
  }

  // Writes rgb.png and nir.png (8 bit) into the test folder.
  void writePair() {
    cv::Mat rgb, nir;
    makePair(rgb, nir);
    ASSERT_TRUE(cv::imwrite(path("rgb.png"), rgb));
    ASSERT_TRUE(cv::imwrite(path("nir.png"), nir));
  }

  // Runs `msstereo ARGS...` with stdout and stderr captured to files outside the output folder.
  CliRun run(const std::vector<std::string>& args) const {
    std::string cmd = shellQuote(MSSTEREO_CLI);
    for (const auto& a : args) cmd += " " + shellQuote(a);
    const fs::path out_file = dir_ / "cli-stdout.txt", err_file = dir_ / "cli-stderr.txt";
    cmd += " >" + shellQuote(out_file.string()) + " 2>" + shellQuote(err_file.string());
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
    r.out = readText(out_file);
    r.err = readText(err_file);
    fs::remove(out_file);
    fs::remove(err_file);
    return r;
  }

  // `process` with the small pair and a rectified geometry; `extra` is appended.
  std::vector<std::string> processArgs(const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> a = {
        "process",    "--rgb", path("rgb.png"),   "--nir",   path("nir.png"),
        "--out",      out_,    "--rectified",     "--focal", "100",
        "--baseline", "0.1",   "--max-disparity", "16",      "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }

  // Every regular file below `root` (recursively), as paths relative to it.
  static std::vector<std::string> filesBelow(const fs::path& root) {
    std::vector<std::string> names;
    std::error_code ec;
    if (!fs::exists(root, ec)) return names;
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (!e.is_directory()) names.push_back(fs::relative(e.path(), root).string());
    return names;
  }

  // Leftover temporaries (".NAME.tmp-...") anywhere in the test folder.
  std::vector<std::string> temporaries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      const std::string n = e.path().filename().string();
      if (!n.empty() && n[0] == '.' && n.find("tmp") != std::string::npos)
        names.push_back(e.path().string());
    }
    return names;
  }

  // The contract for bad input: exit code 2, a message naming each of `needles`, nothing written.
  void expectBadInput(const std::vector<std::string>& args,
                      const std::vector<std::string>& needles) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << "stderr: " << r.err;
    for (const auto& n : needles)
      EXPECT_NE(r.err.find(n), std::string::npos)
          << "stderr does not name '" << n << "': " << r.err;
    // One message from msstereo (a decoder library may add its own line before it).
    int messages = 0;
    for (std::size_t at = 0; at < r.err.size();) {
      const std::size_t end = std::min(r.err.find('\n', at), r.err.size());
      messages += r.err.compare(at, 9, "msstereo ") == 0;
      at = end + 1;
    }
    EXPECT_EQ(messages, 1) << "expected one msstereo message: " << r.err;
    EXPECT_TRUE(filesBelow(out_).empty()) << "output folder has files after a failed run";
    EXPECT_TRUE(temporaries().empty()) << "temporary file left: " << temporaries().front();
  }

  // A complete, valid OpenCV stereo calibration for the small pair; `skip` leaves out an entry,
  // `nan_in_m1` puts a NaN into M1.
  void writeCalibration(const std::string& file, const std::string& skip = "",
                        bool nan_in_m1 = false) const {
    cv::FileStorage fs(path(file), cv::FileStorage::WRITE);
    ASSERT_TRUE(fs.isOpened());
    cv::Mat m = (cv::Mat_<double>(3, 3) << 100, 0, 47.5, 0, 100, 31.5, 0, 0, 1);
    cv::Mat m1 = m.clone();
    if (nan_in_m1) m1.at<double>(0, 2) = std::numeric_limits<double>::quiet_NaN();
    const cv::Mat d = cv::Mat::zeros(1, 5, CV_64F);
    const cv::Mat r = cv::Mat::eye(3, 3, CV_64F);
    const cv::Mat t = (cv::Mat_<double>(3, 1) << -0.1, 0, 0);
    fs << "image_width" << kWidth << "image_height" << kHeight;
    if (skip != "M1") fs << "M1" << m1;
    if (skip != "D1") fs << "D1" << d;
    if (skip != "M2") fs << "M2" << m;
    if (skip != "D2") fs << "D2" << d;
    if (skip != "R") fs << "R" << r;
    if (skip != "T") fs << "T" << t;
    fs.release();
  }

  std::string out_;
};

// ---------------------------------------------------------------------------------------------
// Bad input: exit code 2, the message names the culprit, nothing is written.

TEST_F(CliTest, MissingRgbFile) {
  writePair();
  const std::string missing = path("no-such-rgb.png");
  auto args = processArgs();
  args[2] = missing;
  expectBadInput(args, {missing});
}

TEST_F(CliTest, MissingNirFile) {
  writePair();
  const std::string missing = path("no-such-nir.png");
  auto args = processArgs();
  args[4] = missing;
  expectBadInput(args, {missing});
}

// Tests run as root, where chmod 000 does not stop reading: a folder stands in for an unreadable
// file.
TEST_F(CliTest, UnreadableRgbPathIsAFolder) {
  writePair();
  const std::string folder = path("a-folder.png");
  fs::create_directories(folder);
  auto args = processArgs();
  args[2] = folder;
  expectBadInput(args, {folder});
}

TEST_F(CliTest, CorruptImage) {
  writePair();
  const std::string bad = path("garbage.png");
  {
    cv::RNG rng(7);
    std::ofstream f(bad, std::ios::binary);
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>(rng.uniform(0, 256)));
  }
  auto args = processArgs();
  args[4] = bad;
  expectBadInput(args, {bad});
}

TEST_F(CliTest, TruncatedPng) {
  writePair();
  const std::string bad = path("truncated.png");
  {
    const std::string full = readText(path("rgb.png"));
    std::ofstream f(bad, std::ios::binary);
    f << full.substr(0, full.size() / 3);
  }
  auto args = processArgs();
  args[2] = bad;
  expectBadInput(args, {bad});
}

TEST_F(CliTest, SizeMismatch) {
  writePair();
  cv::Mat rgb, nir;
  makePair(rgb, nir, 80, kHeight);
  ASSERT_TRUE(cv::imwrite(path("nir-small.png"), nir));
  auto args = processArgs();
  args[4] = path("nir-small.png");
  expectBadInput(args, {path("nir-small.png"), path("rgb.png")});
}

TEST_F(CliTest, MaxDisparityEqualToWidth) {
  writePair();
  expectBadInput(processArgs({"--max-disparity", std::to_string(kWidth)}), {"--max-disparity"});
}

TEST_F(CliTest, MaxDisparityLargerThanWidth) {
  writePair();
  expectBadInput(processArgs({"--max-disparity", "500"}), {"--max-disparity"});
}

TEST_F(CliTest, MaxDisparityZero) {
  writePair();
  expectBadInput(processArgs({"--max-disparity", "0"}), {"--max-disparity"});
}

TEST_F(CliTest, MaxDisparityNotANumber) {
  writePair();
  expectBadInput(processArgs({"--max-disparity", "ten"}), {"--max-disparity"});
}

TEST_F(CliTest, RepeatZero) {
  writePair();
  expectBadInput(processArgs({"--repeat", "0"}), {"--repeat"});
}

TEST_F(CliTest, CalibrationMissingEntry) {
  writePair();
  writeCalibration("calib-no-t.yaml", "T");
  expectBadInput({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out", out_,
                  "--calib", path("calib-no-t.yaml"), "--max-disparity", "16", "--quiet"},
                 {path("calib-no-t.yaml"), "'T'"});
}

TEST_F(CliTest, CalibrationNonFiniteEntry) {
  writePair();
  writeCalibration("calib-nan.yaml", "", true);
  std::string text = readText(path("calib-nan.yaml"));
  for (auto& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  ASSERT_NE(text.find(".nan"), std::string::npos)
      << "the test expects cv::FileStorage to write NaN as .nan (any case)";
  expectBadInput({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out", out_,
                  "--calib", path("calib-nan.yaml"), "--max-disparity", "16", "--quiet"},
                 {path("calib-nan.yaml"), "M1"});
}

TEST_F(CliTest, CalibrationFileMissing) {
  writePair();
  expectBadInput({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out", out_,
                  "--calib", path("none.yaml"), "--max-disparity", "16", "--quiet"},
                 {path("none.yaml")});
}

TEST_F(CliTest, UnknownOption) {
  writePair();
  expectBadInput(processArgs({"--bogus"}), {"--bogus"});
}

TEST_F(CliTest, OptionMissingItsValue) {
  writePair();
  std::vector<std::string> args = {"process",       "--rgb",       path("rgb.png"),   "--nir",
                                   path("nir.png"), "--rectified", "--focal",         "100",
                                   "--baseline",    "0.1",         "--max-disparity", "16",
                                   "--out"};
  expectBadInput(args, {"--out"});
}

TEST_F(CliTest, NeitherCalibNorRectified) {
  writePair();
  expectBadInput({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out", out_,
                  "--max-disparity", "16"},
                 {"--calib", "--rectified"});
}

TEST_F(CliTest, RectifiedWithoutFocal) {
  writePair();
  expectBadInput({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out", out_,
                  "--rectified", "--baseline", "0.1", "--max-disparity", "16"},
                 {"--focal"});
}

TEST_F(CliTest, BadConfigUnknownKey) {
  writePair();
  {
    std::ofstream f(path("bad.yaml"));
    f << "max_disparity: 16\nsky:\n  enabled: false\n  no_such_key: 3\n";
  }
  expectBadInput(processArgs({"--config", path("bad.yaml")}), {path("bad.yaml"), "no_such_key"});
}

TEST_F(CliTest, BadRgbSide) {
  writePair();
  expectBadInput(processArgs({"--rgb-side", "up"}), {"--rgb-side"});
}

TEST_F(CliTest, MissingOutOption) {
  writePair();
  expectBadInput({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--rectified",
                  "--focal", "100", "--baseline", "0.1", "--max-disparity", "16"},
                 {"--out"});
}

TEST_F(CliTest, OutIsAnExistingFile) {
  writePair();
  { std::ofstream(out_) << "not a folder"; }
  const CliRun r = run(processArgs());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(out_), std::string::npos) << r.err;
  EXPECT_EQ(readText(out_), "not a folder");
  EXPECT_TRUE(temporaries().empty());
}

TEST_F(CliTest, BothCalibAndRectified) {
  writePair();
  writeCalibration("calib.yaml");
  expectBadInput(processArgs({"--calib", path("calib.yaml")}), {"--calib", "--rectified"});
}

TEST_F(CliTest, NegativeFocal) {
  writePair();
  auto args = processArgs();
  args[9] = "-100";
  ASSERT_EQ(args[8], "--focal");
  expectBadInput(args, {"--focal"});
}

TEST_F(CliTest, NonNumericBaseline) {
  writePair();
  auto args = processArgs();
  args[11] = "ten";
  ASSERT_EQ(args[10], "--baseline");
  expectBadInput(args, {"--baseline"});
}

TEST_F(CliTest, UnknownBackend) {
  writePair();
  expectBadInput(processArgs({"--backend", "warp-drive"}), {"backend"});
}

TEST_F(CliTest, GrayRgbImage) {
  writePair();
  cv::Mat rgb, nir;
  makePair(rgb, nir);
  ASSERT_TRUE(cv::imwrite(path("gray.png"), nir));
  auto args = processArgs();
  args[2] = path("gray.png");
  expectBadInput(args, {path("gray.png")});
}

TEST_F(CliTest, FloatImage) {
  writePair();
  cv::Mat f(kHeight, kWidth, CV_32FC1, cv::Scalar(0.5f));
  ASSERT_TRUE(cv::imwrite(path("float.tiff"), f));
  auto args = processArgs();
  args[4] = path("float.tiff");
  expectBadInput(args, {path("float.tiff")});
}

TEST_F(CliTest, OutputsWithAnUnknownEntry) {
  writePair();
  expectBadInput(processArgs({"--outputs", "disparity,point_cloud"}),
                 {"--outputs", "'point_cloud'"});
  expectBadInput(processArgs({"--outputs", "disparity,,classes"}), {"--outputs", "''"});
  expectBadInput(processArgs({"--outputs", ""}), {"--outputs"});
}

TEST_F(CliTest, CalibrationForOtherImageSize) {
  writePair();
  writeCalibration("calib.yaml");
  cv::Mat rgb, nir;
  makePair(rgb, nir, 80, 60);
  ASSERT_TRUE(cv::imwrite(path("rgb80.png"), rgb));
  ASSERT_TRUE(cv::imwrite(path("nir80.png"), nir));
  expectBadInput({"process", "--rgb", path("rgb80.png"), "--nir", path("nir80.png"), "--out", out_,
                  "--calib", path("calib.yaml"), "--max-disparity", "16", "--quiet"},
                 {path("calib.yaml")});
}

// ---------------------------------------------------------------------------------------------
// Successful runs.

TEST_F(CliTest, ProcessWritesEveryOutput) {
  writePair();
  const CliRun r = run(processArgs());
  ASSERT_EQ(r.code, 0) << r.err;

  const std::set<std::string> names(msstereo::outputFileNames().begin(),
                                    msstereo::outputFileNames().end());
  std::set<std::string> present;
  for (const auto& f : filesBelow(out_)) present.insert(f);
  EXPECT_EQ(present, names) << "the output folder must hold exactly outputFileNames()";
  for (const auto& n : msstereo::outputFileNames()) {
    const fs::path p = fs::path(out_) / n;
    ASSERT_TRUE(fs::exists(p)) << n;
    EXPECT_GT(fs::file_size(p), 0u) << n;
  }
  EXPECT_TRUE(temporaries().empty());

  const cv::Mat disparity = msstereo::readPfm(out_ + "/disparity.pfm");
  EXPECT_EQ(disparity.type(), CV_32FC1);
  EXPECT_EQ(disparity.cols, kWidth);
  EXPECT_EQ(disparity.rows, kHeight);
  double finite_pct = 0;
  const double median = finiteMedian(disparity, &finite_pct);
  EXPECT_NEAR(median, kShift, 1.0) << "finite " << finite_pct << " %";

  const auto report = nlohmann::json::parse(readText(out_ + "/report.json"));
  EXPECT_EQ(report.at("image").at("width").get<int>(), kWidth);
  EXPECT_EQ(report.at("image").at("height").get<int>(), kHeight);
  ASSERT_TRUE(report.at("timings_ms_median").is_object());
  EXPECT_FALSE(report.at("timings_ms_median").empty());
  EXPECT_EQ(report.at("repeat").get<int>(), 1);
}

TEST_F(CliTest, ProcessIsQuietWithQuiet) {
  writePair();
  const CliRun r = run(processArgs());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
}

TEST_F(CliTest, ProcessWithoutQuietPrintsTimings) {
  writePair();
  auto args = processArgs();
  args.pop_back();  // --quiet
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("total"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(out_), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("outputs written in"), std::string::npos) << r.out;
}

TEST_F(CliTest, RepeatThree) {
  writePair();
  const CliRun r = run(processArgs({"--repeat", "3"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(readText(out_ + "/report.json"));
  EXPECT_EQ(report.at("repeat").get<int>(), 3);
  EXPECT_FALSE(report.at("timings_ms_median").empty());
  // The memory figures of issue 13: peak RSS, and the page faults of the large buffers timed
  // before the first frame (Pipeline::prepare).
  EXPECT_GT(report.at("peak_rss_mb").get<double>(), 1.0);
  EXPECT_GE(report.at("prepare_ms").get<double>(), 0.0);
  EXPECT_GT(report.at("first_frame_ms").get<double>(), 0.0);
  // Every run's total in order: the first is first_frame_ms, and the median is one of them.
  const auto frames = report.at("total_ms_frames").get<std::vector<double>>();
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames.front(), report.at("first_frame_ms").get<double>());
  std::vector<double> sorted = frames;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted[1], report.at("total_ms_median").get<double>());
  // Decoding two images is never free.
  EXPECT_GT(report.at("read_ms").get<double>(), 0.0);
  // Page faults per frame, counted: present, and none negative.
  EXPECT_GE(report.at("first_frame_page_faults").get<long>(), 0);
  EXPECT_GE(report.at("page_faults_median").get<long>(), 0);
  // Process CPU time per stage beside the wall time: the same stages, none negative, and a frame
  // of this size cannot take no CPU at all.
  const auto& wall = report.at("timings_ms_median");
  const auto& cpu = report.at("cpu_ms_median");
  ASSERT_EQ(cpu.size(), wall.size());
  double sum = 0;
  for (auto it = wall.begin(); it != wall.end(); ++it) {
    ASSERT_TRUE(cpu.contains(it.key())) << it.key();
    EXPECT_GE(cpu.at(it.key()).get<double>(), 0.0) << it.key();
    sum += cpu.at(it.key()).get<double>();
  }
  EXPECT_GT(report.at("total_cpu_ms_median").get<double>(), 0.0);
  EXPECT_GT(sum, 0.0);
  // The stages in the order they ran: the first is the sky mask, each named once.
  const auto& order = report.at("stages");
  ASSERT_EQ(order.size(), wall.size());
  EXPECT_EQ(order.at(0).get<std::string>(), "sky_mask");
  for (const auto& s : order) EXPECT_TRUE(wall.contains(s.get<std::string>())) << s;
}

TEST_F(CliTest, SixteenBitInputs) {
  cv::Mat rgb, nir, rgb16, nir16;
  makePair(rgb, nir);
  rgb.convertTo(rgb16, CV_16U, 257.0);
  nir.convertTo(nir16, CV_16U, 257.0);
  ASSERT_TRUE(cv::imwrite(path("rgb.png"), rgb16));
  ASSERT_TRUE(cv::imwrite(path("nir.png"), nir16));
  ASSERT_EQ(cv::imread(path("rgb.png"), cv::IMREAD_UNCHANGED).depth(), CV_16U);
  const CliRun r = run(processArgs());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& n : msstereo::outputFileNames())
    EXPECT_TRUE(fs::exists(fs::path(out_) / n)) << n;
  const cv::Mat disparity = msstereo::readPfm(out_ + "/disparity.pfm");
  EXPECT_EQ(disparity.size(), cv::Size(kWidth, kHeight));
}

TEST_F(CliTest, ThreeChannelNirWorksWithNotice) {
  cv::Mat rgb, nir, nir3;
  makePair(rgb, nir);
  cv::cvtColor(nir, nir3, cv::COLOR_GRAY2BGR);
  ASSERT_TRUE(cv::imwrite(path("rgb.png"), rgb));
  ASSERT_TRUE(cv::imwrite(path("nir.png"), nir3));
  auto args = processArgs();
  args.pop_back();  // --quiet would hide the notice
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("notice"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(path("nir.png")), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(out_ + "/report.json"));
}

TEST_F(CliTest, CalibratedPairIsRectifiedAndProcessed) {
  writePair();
  writeCalibration("calib.yaml");
  const CliRun r = run({"process", "--rgb", path("rgb.png"), "--nir", path("nir.png"), "--out",
                        out_, "--calib", path("calib.yaml"), "--max-disparity", "16", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(readText(out_ + "/report.json"));
  EXPECT_GT(report.at("geometry").at("focal_px").get<double>(), 0.0);
  EXPECT_NEAR(report.at("geometry").at("baseline_m").get<double>(), 0.1, 1e-6);
}

TEST_F(CliTest, RgbOnTheRight) {
  cv::Mat rgb, nir;
  makePair(rgb, nir, kWidth, kHeight, false);
  ASSERT_TRUE(cv::imwrite(path("rgb.png"), rgb));
  ASSERT_TRUE(cv::imwrite(path("nir.png"), nir));
  const CliRun r = run(processArgs({"--rgb-side", "right"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(readText(out_ + "/report.json"));
  EXPECT_EQ(report.at("geometry").at("rgb_side").get<std::string>(), "right");
  EXPECT_NEAR(finiteMedian(msstereo::readPfm(out_ + "/disparity.pfm")), kShift, 1.0);
}

TEST_F(CliTest, PrincipalPointIsReported) {
  writePair();
  const CliRun r = run(processArgs({"--cx", "40.5", "--cy", "30"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(readText(out_ + "/report.json"));
  EXPECT_DOUBLE_EQ(report.at("geometry").at("cx").get<double>(), 40.5);
  EXPECT_DOUBLE_EQ(report.at("geometry").at("cy").get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(report.at("geometry").at("focal_px").get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(report.at("geometry").at("baseline_m").get<double>(), 0.1);
}

// The pipeline keeps its working memory between repeats and splits work over threads; neither
// may change the result.
TEST_F(CliTest, ResultIndependentOfRepeatAndThreads) {
  writePair();
  ASSERT_EQ(run(processArgs({"--threads", "1"})).code, 0);
  const std::string one = readText(out_ + "/disparity.pfm");
  const std::string ndvi_one = readText(out_ + "/ndvi.tiff");
  ASSERT_EQ(run(processArgs({"--threads", "2", "--repeat", "3"})).code, 0);
  EXPECT_TRUE(readText(out_ + "/disparity.pfm") == one)
      << "disparity differs between --threads 1 and --threads 2 --repeat 3";
  EXPECT_TRUE(readText(out_ + "/ndvi.tiff") == ndvi_one);
}

TEST_F(CliTest, RerunIntoSameFolderReplacesOutputs) {
  writePair();
  ASSERT_EQ(run(processArgs()).code, 0);
  ASSERT_EQ(run(processArgs({"--repeat", "2"})).code, 0);
  std::set<std::string> present;
  for (const auto& f : filesBelow(out_)) present.insert(f);
  EXPECT_EQ(present, std::set<std::string>(msstereo::outputFileNames().begin(),
                                           msstereo::outputFileNames().end()));
  const auto report = nlohmann::json::parse(readText(out_ + "/report.json"));
  EXPECT_EQ(report.at("repeat").get<int>(), 2);
}

// --outputs writes the files it names (and report.json), no other; a rerun into the same folder
// with fewer removes the earlier run's others, one with more or all brings them back.
TEST_F(CliTest, OutputsWritesTheSelectionAndRemovesTheRest) {
  writePair();
  auto present = [&] {
    const std::vector<std::string> files = filesBelow(out_);
    return std::set<std::string>(files.begin(), files.end());
  };
  ASSERT_EQ(run(processArgs()).code, 0);
  const std::string full_disparity = readText(out_ + "/disparity.pfm");
  const CliRun r = run(processArgs({"--outputs", "disparity,cloud_rgb.ply,pcd"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(present(),
            (std::set<std::string>{"disparity.pfm", "disparity.png", "cloud_rgb.ply",
                                   "cloud_rgb.pcd", "cloud_classified.pcd", "report.json"}));
  EXPECT_EQ(readText(out_ + "/disparity.pfm"), full_disparity);
  const auto report = nlohmann::json::parse(readText(out_ + "/report.json"));
  EXPECT_EQ(report.at("outputs").get<std::vector<std::string>>(),
            (std::vector<std::string>{"disparity.pfm", "disparity.png", "cloud_classified.pcd",
                                      "cloud_rgb.pcd", "cloud_rgb.ply", "report.json"}));
  ASSERT_EQ(run(processArgs({"--outputs", "pictures"})).code, 0);
  std::set<std::string> pictures{"report.json"};
  for (const auto& n : msstereo::outputFileNames())
    if (n.size() > 4 && n.compare(n.size() - 4, 4, ".png") == 0) pictures.insert(n);
  EXPECT_EQ(present(), pictures);
  ASSERT_EQ(run(processArgs({"--outputs", "all"})).code, 0);
  EXPECT_EQ(present(), std::set<std::string>(msstereo::outputFileNames().begin(),
                                             msstereo::outputFileNames().end()));
  EXPECT_TRUE(temporaries().empty());
}

// A failed run must not touch the outputs of an earlier successful one in the same folder.
TEST_F(CliTest, FailedRunKeepsEarlierOutputs) {
  writePair();
  ASSERT_EQ(run(processArgs()).code, 0);
  const std::string before = readText(out_ + "/disparity.pfm");
  auto args = processArgs();
  args[4] = path("missing-nir.png");
  EXPECT_EQ(run(args).code, 2);
  EXPECT_EQ(readText(out_ + "/disparity.pfm"), before);
  EXPECT_EQ(filesBelow(out_).size(), msstereo::outputFileNames().size());
  EXPECT_TRUE(temporaries().empty());
}

TEST_F(CliTest, PrintConfigLoadsBack) {
  const CliRun r = run({"process", "--max-disparity", "33", "--print-config"});
  ASSERT_EQ(r.code, 0) << r.err;
  {
    std::ofstream f(path("printed.yaml"));
    f << r.out;
  }
  const msstereo::Config loaded = msstereo::loadConfig(path("printed.yaml"));
  EXPECT_EQ(loaded.max_disparity, 33);
  const msstereo::Config defaults;
  EXPECT_EQ(loaded.sky.enabled, defaults.sky.enabled);
  EXPECT_EQ(loaded.aggregation.method, defaults.aggregation.method);
  EXPECT_DOUBLE_EQ(loaded.descriptor.local_weight, defaults.descriptor.local_weight);
}

TEST_F(CliTest, PrintConfigShowsLoadedConfig) {
  {
    std::ofstream f(path("c.yaml"));
    f << "sky:\n  enabled: false\nndvi:\n  threshold: 0.35\n";
  }
  const CliRun r = run({"process", "--config", path("c.yaml"), "--print-config"});
  ASSERT_EQ(r.code, 0) << r.err;
  {
    std::ofstream f(path("printed.yaml"));
    f << r.out;
  }
  const msstereo::Config loaded = msstereo::loadConfig(path("printed.yaml"));
  EXPECT_FALSE(loaded.sky.enabled);
  EXPECT_DOUBLE_EQ(loaded.ndvi.threshold, 0.35);
}

TEST_F(CliTest, NoArgumentsIsUsageError) {
  const CliRun r = run({});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE((r.out + r.err).find("usage"), std::string::npos);
}

TEST_F(CliTest, UnknownCommandIsUsageError) {
  const CliRun r = run({"frobnicate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
}

TEST_F(CliTest, Version) {
  const CliRun r = run({"version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find(std::string("msstereo ") + MSSTEREO_VERSION), std::string::npos) << r.out;
}

TEST_F(CliTest, ProcessHelpListsEveryOption) {
  const CliRun r = run({"process", "--help"});
  ASSERT_EQ(r.code, 0);
  for (const char* option :
       {"--rgb", "--nir", "--out", "--calib", "--rectified", "--focal", "--baseline", "--cx",
        "--cy", "--rgb-side", "--max-disparity", "--config", "--repeat", "--backend", "--threads",
        "--quiet", "--print-config"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
}

// Writes a little-endian grayscale PFM by hand (bottom row first, as the format stores it), so
// the test does not depend on the library's writer.
void writePfmByHand(const std::string& file, const cv::Mat& m) {
  std::ofstream f(file, std::ios::binary);
  f << "Pf\n" << m.cols << " " << m.rows << "\n-1\n";
  for (int y = m.rows - 1; y >= 0; --y)
    f.write(reinterpret_cast<const char*>(m.ptr<float>(y)),
            static_cast<std::streamsize>(m.cols * sizeof(float)));
}

TEST_F(CliTest, EvalJsonOnHandMadePfm) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat gt(10, 10, CV_32F, cv::Scalar(5.0f));
  gt.at<float>(0, 0) = inf;  // unknown
  gt.at<float>(0, 1) = inf;
  cv::Mat est(10, 10, CV_32F, cv::Scalar(5.2f));
  est.row(1).setTo(8.0f);                // 10 pixels off by 3: bad-2
  est(cv::Rect(0, 2, 5, 1)).setTo(nan);  // 5 missing: bad
  est.row(3).setTo(6.5f);                // 10 off by 1.5: bad-1, not bad-2
  writePfmByHand(path("gt.pfm"), gt);
  writePfmByHand(path("est.pfm"), est);

  const CliRun r = run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("known").get<long>(), 98);
  EXPECT_EQ(j.at("estimated").get<long>(), 93);
  EXPECT_NEAR(j.at("bad2").get<double>(), 100.0 * 15 / 98, 1e-6);
  EXPECT_NEAR(j.at("bad1").get<double>(), 100.0 * 25 / 98, 1e-6);
  EXPECT_NEAR(j.at("bad4").get<double>(), 100.0 * 5 / 98, 1e-6);
  EXPECT_NEAR(j.at("density").get<double>(), 100.0 * 93 / 98, 1e-6);
  const double mean = (10 * 3.0 + 10 * 1.5 + 73 * 0.2) / 93;
  EXPECT_NEAR(j.at("mean_error").get<double>(), mean, 1e-4);
}

TEST_F(CliTest, EvalWithMask) {
  cv::Mat gt(8, 8, CV_32F, cv::Scalar(3.0f));
  cv::Mat est = gt.clone();
  est(cv::Rect(0, 0, 8, 4)).setTo(10.0f);  // top half wrong
  writePfmByHand(path("gt.pfm"), gt);
  writePfmByHand(path("est.pfm"), est);
  cv::Mat mask(8, 8, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 2, 8, 4)).setTo(255);  // rows 2..5: half of them wrong
  ASSERT_TRUE(cv::imwrite(path("mask.png"), mask));
  const CliRun r = run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.pfm"), "--mask",
                        path("mask.png"), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("known").get<long>(), 32);
  EXPECT_NEAR(j.at("bad2").get<double>(), 50.0, 1e-9);
}

TEST_F(CliTest, EvalTableAndPngGroundTruth) {
  // Middlebury-style 8-bit ground truth scaled by 4 (value 20 = 5 px, 0 = unknown).
  cv::Mat gt8(6, 6, CV_8UC1, cv::Scalar(20));
  gt8.at<std::uint8_t>(0, 0) = 0;
  ASSERT_TRUE(cv::imwrite(path("gt.png"), gt8));
  cv::Mat est(6, 6, CV_32F, cv::Scalar(5.0f));
  est.at<float>(5, 5) = 9.0f;
  writePfmByHand(path("est.pfm"), est);
  const CliRun r = run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.png"),
                        "--gt-scale", "4", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("known").get<long>(), 35);
  EXPECT_NEAR(j.at("bad2").get<double>(), 100.0 / 35, 1e-9);
  const CliRun table =
      run({"eval", "--disparity", path("est.pfm"), "--gt", path("gt.png"), "--gt-scale", "4"});
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("bad-2"), std::string::npos) << table.out;
}

TEST_F(CliTest, EvalSizeMismatch) {
  writePfmByHand(path("a.pfm"), cv::Mat(4, 4, CV_32F, cv::Scalar(1.0f)));
  writePfmByHand(path("b.pfm"), cv::Mat(4, 5, CV_32F, cv::Scalar(1.0f)));
  const CliRun r = run({"eval", "--disparity", path("a.pfm"), "--gt", path("b.pfm")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(path("b.pfm")), std::string::npos) << r.err;
}

TEST_F(CliTest, EvalMissingGroundTruth) {
  cv::Mat est(4, 4, CV_32F, cv::Scalar(1.0f));
  writePfmByHand(path("est.pfm"), est);
  const CliRun r = run({"eval", "--disparity", path("est.pfm"), "--gt", path("none.pfm")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(path("none.pfm")), std::string::npos) << r.err;
}

TEST_F(CliTest, Demo) {
  const std::string demo = path("demo");
  const CliRun r = run({"demo", "--out", demo});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(demo + "/output/overlay.png"));
  EXPECT_TRUE(fs::exists(demo + "/input/gt.pfm"));
  EXPECT_NE(r.out.find("bad-2"), std::string::npos) << r.out;
}

}  // namespace
