// Acquisition against Aravis's in-process fake cameras: pixel formats, pairing, trigger set-up,
// paired software-triggered acquisition, recording read back, the capture CLI, faults.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "msstereo/acquisition.hpp"
#include "msstereo/types.hpp"
#include "test_acquire_support.hpp"
#include "test_support.hpp"

namespace msstereo {
namespace {

using test::ChildProcess;
using test::TempDirTest;

AcquisitionConfig fakeConfig(int width = 64, int height = 48) {
  AcquisitionConfig c;
  c.rgb = {"fake:TRGB", "BayerRG8", width, height, 0, -1};
  c.nir = {"fake:TNIR", "Mono8", width, height, 0, -1};
  c.buffers = 4;
  c.software_trigger_frame_rate = 200;
  return c;
}

TEST(AcquireConvert, FormatsGiveOpenCvImages) {
  // An 8x8 Bayer RG mosaic (R G / G B) of a uniform colour: R pixels 200, G 100, B 50.
  std::vector<std::uint8_t> bayer(64);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      bayer[y * 8 + x] = y % 2 == 0 ? (x % 2 == 0 ? 200 : 100) : (x % 2 == 0 ? 100 : 50);
  const cv::Mat bgr = convertPixels("BayerRG8", bayer.data(), bayer.size(), 8, 8);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  const cv::Vec3b centre = bgr.at<cv::Vec3b>(4, 4);
  EXPECT_EQ(centre, cv::Vec3b(50, 100, 200));
  // The same bytes read as BayerBG (B G / G R) swap red and blue.
  EXPECT_EQ(convertPixels("BayerBG8", bayer.data(), bayer.size(), 8, 8).at<cv::Vec3b>(3, 3),
            cv::Vec3b(200, 100, 50));

  const std::vector<std::uint8_t> rgb = {10, 20, 30, 40, 50, 60};
  const cv::Mat m = convertPixels("RGB8", rgb.data(), rgb.size(), 2, 1);
  EXPECT_EQ(m.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
  EXPECT_EQ(m.at<cv::Vec3b>(0, 1), cv::Vec3b(60, 50, 40));

  const std::vector<std::uint16_t> mono12 = {0, 1, 4095, 2048};
  const cv::Mat m12 = convertPixels("Mono12", mono12.data(), 8, 2, 2);
  ASSERT_EQ(m12.type(), CV_16UC1);
  EXPECT_EQ(m12.at<std::uint16_t>(0, 1), 16);
  EXPECT_EQ(m12.at<std::uint16_t>(1, 0), 65520);
  const cv::Mat m16 = convertPixels("Mono16", mono12.data(), 8, 2, 2);
  EXPECT_EQ(m16.at<std::uint16_t>(1, 0), 4095);
  const cv::Mat m8 = convertPixels("Mono8", rgb.data(), rgb.size(), 3, 2);
  EXPECT_EQ(m8.at<std::uint8_t>(1, 2), 60);

  EXPECT_THROW(convertPixels("Mono8", rgb.data(), rgb.size(), 4, 2), InputError);  // short
  EXPECT_THROW(convertPixels("YUV422_8", rgb.data(), rgb.size(), 1, 1), InputError);
}

Frame frameAt(std::uint64_t ms, int id) {
  Frame f;
  f.timestamp_ns = ms * 1000000ull;
  f.frame_id = id;
  return f;
}

TEST(AcquirePairing, PairsWithinToleranceAndCountsTheRest) {
  FramePairer pairer(5.0);
  EXPECT_FALSE(pairer.push(true, frameAt(100, 1)));
  auto p = pairer.push(false, frameAt(103, 1));  // 3 ms apart: a pair
  ASSERT_TRUE(p);
  EXPECT_EQ(p->rgb.frame_id, 1u);
  EXPECT_EQ(p->nir.frame_id, 1u);
  // The NIR frame of 200 ms was lost: RGB 200 can only meet NIR 300 (too far) -> unpaired.
  EXPECT_FALSE(pairer.push(true, frameAt(200, 2)));
  EXPECT_FALSE(pairer.push(true, frameAt(300, 3)));
  p = pairer.push(false, frameAt(298, 3));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->rgb.frame_id, 3u);
  EXPECT_EQ(pairer.stats().unpaired_rgb, 1u);
  EXPECT_EQ(pairer.stats().unpaired_nir, 0u);
  // 6 ms apart is outside the tolerance: never mixed.
  EXPECT_FALSE(pairer.push(true, frameAt(400, 4)));
  EXPECT_FALSE(pairer.push(false, frameAt(406, 4)));
  pairer.finish();
  EXPECT_EQ(pairer.stats().pairs, 2u);
  EXPECT_EQ(pairer.stats().unpaired_rgb, 2u);
  EXPECT_EQ(pairer.stats().unpaired_nir, 1u);
  EXPECT_THROW(FramePairer(-1.0), InputError);
}

TEST(AcquireFake, SoftwareTriggeredPairsAreConfiguredAndPaired) {
  AcquisitionConfig config = fakeConfig();
  config.rgb.exposure_us = 3000;
  std::vector<std::string> notices;
  CameraPair cameras(config, &notices);
  // The fake cameras lack only the frame-rate enable switch, and say so.
  ASSERT_EQ(notices.size(), 2u);
  for (const auto& n : notices)
    EXPECT_NE(n.find("AcquisitionFrameRateEnable"), std::string::npos) << n;
  for (const bool rgb : {true, false}) {
    EXPECT_NEAR(std::stod(cameras.feature(rgb, "AcquisitionFrameRate")), 200.0, 1e-3);
    EXPECT_EQ(cameras.feature(rgb, "TriggerMode"), "On");
    EXPECT_EQ(cameras.feature(rgb, "TriggerSource"), "Software");
    EXPECT_EQ(cameras.feature(rgb, "Width"), "64");
  }
  EXPECT_DOUBLE_EQ(cameras.exposure(true), 3000.0);
  cameras.setExposure(false, 1234);
  EXPECT_DOUBLE_EQ(cameras.exposure(false), 1234.0);
  cameras.setExposure(false, 1e12);  // clamped to the camera's range
  EXPECT_DOUBLE_EQ(cameras.exposure(false), cameras.exposureRange(false).second);
  std::uint64_t last_rgb = 0;
  for (int i = 0; i < 4; ++i) {
    const FramePair pair = cameras.next();
    EXPECT_EQ(pair.rgb.image.type(), CV_8UC3);
    EXPECT_EQ(pair.nir.image.type(), CV_8UC1);
    EXPECT_EQ(pair.rgb.image.size(), cv::Size(64, 48));
    EXPECT_EQ(pair.rgb.pixel_format, "BayerRG8");
    const auto gap = pair.rgb.timestamp_ns > pair.nir.timestamp_ns
                         ? pair.rgb.timestamp_ns - pair.nir.timestamp_ns
                         : pair.nir.timestamp_ns - pair.rgb.timestamp_ns;
    EXPECT_LE(gap, std::uint64_t(config.pair_tolerance_ms * 1e6));
    EXPECT_GT(pair.rgb.timestamp_ns, last_rgb);
    last_rgb = pair.rgb.timestamp_ns;
  }
  EXPECT_EQ(cameras.stats().pairs, 4u);
}

TEST(AcquireFake, HardwareTriggerSetUpSkipsMissingLineFeatures) {
  AcquisitionConfig config = fakeConfig();
  config.trigger = "hardware";
  config.frame_rate = 7.5;
  std::vector<std::string> notices;
  CameraPair cameras(config, &notices);
  // The master (RGB) free-runs at the rate; the slave waits for its input line.
  EXPECT_EQ(cameras.feature(true, "TriggerMode"), "Off");
  EXPECT_NEAR(std::stod(cameras.feature(true, "AcquisitionFrameRate")), 7.5, 1e-3);
  EXPECT_EQ(cameras.feature(false, "TriggerMode"), "On");
  EXPECT_EQ(cameras.feature(false, "TriggerSource"), "Line0");
  EXPECT_EQ(cameras.feature(false, "TriggerActivation"), "RisingEdge");
  // The fake camera has no line features: each is named in a notice instead of failing.
  std::string all;
  for (const auto& n : notices) all += n + "\n";
  EXPECT_NE(all.find("LineSelector"), std::string::npos) << all;
  EXPECT_NE(all.find("LineSource"), std::string::npos) << all;

  // A required feature under a vendor name the camera lacks is an error naming it.
  config.features.trigger_source = "VendorTriggerSource";
  try {
    CameraPair bad(config, nullptr);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("VendorTriggerSource"), std::string::npos) << e.what();
  }
}

TEST(AcquireFake, MissingCameraListsTheCamerasFound) {
  AcquisitionConfig config = fakeConfig();
  config.nir.id = "no-such-camera-42";
  try {
    CameraPair cameras(config, nullptr);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no-such-camera-42"), std::string::npos) << m;
    EXPECT_NE(m.find("cameras found"), std::string::npos) << m;
    EXPECT_NE(m.find("Fake_1"), std::string::npos) << m;  // the fake interface's camera
  }
}

class AcquireRecord : public TempDirTest {};

TEST_F(AcquireRecord, RecordedPairsReadBackIdentical) {
  AcquisitionConfig config = fakeConfig(40, 30);
  config.nir.pixel_format = "Mono16";  // 16-bit files where the camera gives 16 bits
  CameraPair cameras(config, nullptr);
  for (int i = 0; i < 3; ++i) {
    const FramePair pair = cameras.next();
    const PairRecord rec =
        recordPair(path("pairs"), i, pair, {1.0, 1.1, 0.9}, 1.2, i == 2 ? "tiff" : "png");
    const cv::Mat rgb = cv::imread(rec.rgb_file, cv::IMREAD_UNCHANGED);
    const cv::Mat nir = cv::imread(rec.nir_file, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(rgb.type(), pair.rgb.image.type());
    ASSERT_EQ(nir.type(), CV_16UC1);
    EXPECT_EQ(cv::norm(rgb, pair.rgb.image, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(nir, pair.nir.image, cv::NORM_INF), 0.0);
    const auto meta = nlohmann::json::parse(test::readText(rec.metadata_file));
    EXPECT_EQ(meta["rgb"]["timestamp_ns"].get<std::uint64_t>(), pair.rgb.timestamp_ns);
    EXPECT_EQ(meta["nir"]["frame_id"].get<std::uint64_t>(), pair.nir.frame_id);
    EXPECT_EQ(meta["nir"]["bits"].get<int>(), 16);
    EXPECT_DOUBLE_EQ(meta["rgb"]["exposure_us"].get<double>(), pair.rgb.exposure_us);
    EXPECT_DOUBLE_EQ(meta["gray_card_gains"]["nir"].get<double>(), 1.2);
  }
  EXPECT_THROW(recordPair(path("pairs"), 9, cameras.next(), {1, 1, 1}, 1, "jpg"), InputError);
  EXPECT_FALSE(std::filesystem::exists(path("pairs/000009_rgb.jpg")));
}

std::string cli() {
  return MSSTEREO_CLI;
}

TEST_F(AcquireRecord, CaptureFakeCliRecordsPairsWithMetadata) {
  const std::string out = path("cap");
  const std::string cmd = test::shellQuote(cli()) + " capture --fake --out " +
                          test::shellQuote(out) + " --frames 5 --quiet";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(test::checkRecordedPairs(out + "/pairs", false), 5);
  const auto summary = nlohmann::json::parse(test::readText(out + "/capture.json"));
  EXPECT_EQ(summary["recorded_pairs"].get<int>(), 5);
  EXPECT_EQ(summary["end_reason"].get<std::string>(), "frames");
  EXPECT_EQ(summary["stats"]["pairs"].get<int>(), 5);
  const cv::Mat rgb = cv::imread(out + "/pairs/000004_rgb.png", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(rgb.size(), cv::Size(320, 240));
  EXPECT_EQ(rgb.channels(), 3);
  // The exposure loop wrote new exposures through Aravis: the metadata shows them changing.
  std::set<double> exposures;
  for (int i = 0; i < 5; ++i) {
    const auto meta =
        nlohmann::json::parse(test::readText(out + "/pairs/00000" + std::to_string(i) + ".json"));
    exposures.insert(meta["rgb"]["exposure_us"].get<double>());
  }
  EXPECT_GT(exposures.size(), 1u);
}

TEST_F(AcquireRecord, CaptureCliErrors) {
  const std::string out = path("cap");
  const auto run = [&](const std::string& args) {
    const std::string cmd = test::shellQuote(cli()) + " capture " + args + " > " +
                            test::shellQuote(path("log")) + " 2>&1";
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  EXPECT_EQ(run("--rgb-camera nope-rgb --nir-camera fake:N --out " + test::shellQuote(out)), 2);
  const std::string log = test::readText(path("log"));
  EXPECT_NE(log.find("nope-rgb"), std::string::npos) << log;
  EXPECT_NE(log.find("cameras found"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(run("--fake --out " + test::shellQuote(out) + " --trigger sometimes"), 2);
  EXPECT_NE(test::readText(path("log")).find("sometimes"), std::string::npos);
  EXPECT_EQ(
      run("--fake --out " + test::shellQuote(out) + " --calib " + test::shellQuote(path("x.yaml"))),
      2);
  EXPECT_NE(test::readText(path("log")).find("--process"), std::string::npos);
  EXPECT_EQ(run("--fake --out " + test::shellQuote(out) + " --process"), 2);
  EXPECT_NE(test::readText(path("log")).find("--calib"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out + "/pairs"));
  std::ofstream(path("bad.yaml")) << "exposure:\n  kp: 0.1\n  colour: 3\n";
  EXPECT_EQ(run("--fake --out " + test::shellQuote(out) + " --config " +
                test::shellQuote(path("bad.yaml"))),
            2);
  EXPECT_NE(test::readText(path("log")).find("exposure.colour"), std::string::npos)
      << test::readText(path("log"));
}

TEST_F(AcquireRecord, SigintEndsCaptureCleanly) {
  const std::string out = path("cap");
  ChildProcess capture({cli(), "capture", "--fake", "--out", out, "--frames", "0"}, path("log"));
  ASSERT_TRUE(test::waitForFile(out + "/pairs/000002.json", 20)) << test::readText(path("log"));
  capture.signal(SIGINT);
  EXPECT_EQ(capture.wait(20), 0) << test::readText(path("log"));
  const auto summary = nlohmann::json::parse(test::readText(out + "/capture.json"));
  EXPECT_EQ(summary["end_reason"].get<std::string>(), "interrupted");
  EXPECT_EQ(test::checkRecordedPairs(out + "/pairs", false), summary["recorded_pairs"].get<int>());
}

TEST_F(AcquireRecord, ProcessRunsThePipelinePerPairWithRectification) {
  // An ideal calibration of two 320x240 cameras 10 cm apart: rectification is (nearly) the
  // identity, so the folder shows the Rectifier and the pipeline run per captured pair.
  cv::FileStorage fs(path("stereo.yaml"), cv::FileStorage::WRITE);
  const cv::Mat M = (cv::Mat_<double>(3, 3) << 300, 0, 159.5, 0, 300, 119.5, 0, 0, 1);
  fs << "M1" << M << "D1" << cv::Mat::zeros(1, 5, CV_64F) << "M2" << M << "D2"
     << cv::Mat::zeros(1, 5, CV_64F) << "R" << cv::Mat::eye(3, 3, CV_64F) << "T"
     << (cv::Mat_<double>(3, 1) << -0.1, 0, 0) << "width" << 320 << "height" << 240;
  fs.release();
  const std::string out = path("cap");
  const std::string cmd = test::shellQuote(cli()) + " capture --fake --out " +
                          test::shellQuote(out) + " --frames 2 --quiet --process --calib " +
                          test::shellQuote(path("stereo.yaml")) + " --max-disparity 16";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const std::string frame : {"000000", "000001"}) {
    const std::string dir = out + "/frames/" + frame;
    EXPECT_TRUE(std::filesystem::exists(dir + "/disparity.pfm")) << dir;
    EXPECT_TRUE(std::filesystem::exists(dir + "/ndvi.tiff")) << dir;
    const auto report = nlohmann::json::parse(test::readText(dir + "/report.json"));
    EXPECT_NEAR(report["baseline_m"].get<double>(), 0.1, 1e-6);
    EXPECT_GT(report["focal_px"].get<double>(), 250.0);
    EXPECT_EQ(report["gray_card_rows"], 0);
  }
  // --outputs: each processed frame holds the files it names and report.json, nothing else.
  const std::string out4 = path("cap4");
  const std::string cmd4 = test::shellQuote(cli()) + " capture --fake --out " +
                           test::shellQuote(out4) + " --frames 2 --quiet --process --calib " +
                           test::shellQuote(path("stereo.yaml")) +
                           " --max-disparity 16 --outputs disparity.pfm,obstacles";
  ASSERT_EQ(std::system(cmd4.c_str()), 0) << cmd4;
  for (const std::string frame : {"000000", "000001"}) {
    std::set<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(out4 + "/frames/" + frame))
      names.insert(e.path().filename().string());
    EXPECT_EQ(names, (std::set<std::string>{"disparity.pfm", "obstacles.json", "report.json"}))
        << frame;
  }
  // The rig's gray card in the calibration and the traversability settings of the pipeline
  // config reach the frames, as in `process --calib --config`.
  cv::FileStorage fs3(path("card.yaml"), cv::FileStorage::WRITE);
  fs3 << "M1" << M << "D1" << cv::Mat::zeros(1, 5, CV_64F) << "M2" << M << "D2"
      << cv::Mat::zeros(1, 5, CV_64F) << "R" << cv::Mat::eye(3, 3, CV_64F) << "T"
      << (cv::Mat_<double>(3, 1) << -0.1, 0, 0) << "width" << 320 << "height" << 240
      << "gray_card_rows" << 24;
  fs3.release();
  std::ofstream(path("pipeline.yaml")) << "traversability:\n  cell_size: 0.125\n";
  const std::string out3 = path("cap3");
  const std::string cmd3 = test::shellQuote(cli()) + " capture --fake --out " +
                           test::shellQuote(out3) + " --frames 1 --quiet --process --calib " +
                           test::shellQuote(path("card.yaml")) + " --pipeline-config " +
                           test::shellQuote(path("pipeline.yaml")) + " --max-disparity 16";
  ASSERT_EQ(std::system(cmd3.c_str()), 0) << cmd3;
  const std::string frame3 = out3 + "/frames/000000";
  EXPECT_EQ(nlohmann::json::parse(test::readText(frame3 + "/report.json"))["gray_card_rows"], 24);
  EXPECT_NE(test::readText(frame3 + "/traversability.yaml").find("resolution: 0.125\n"),
            std::string::npos);
  // A calibration for another image size is refused before anything is recorded.
  cv::FileStorage fs2(path("other.yaml"), cv::FileStorage::WRITE);
  fs2 << "M1" << M << "D1" << cv::Mat::zeros(1, 5, CV_64F) << "M2" << M << "D2"
      << cv::Mat::zeros(1, 5, CV_64F) << "R" << cv::Mat::eye(3, 3, CV_64F) << "T"
      << (cv::Mat_<double>(3, 1) << -0.1, 0, 0) << "width" << 640 << "height" << 480;
  fs2.release();
  const std::string out2 = path("cap2");
  const std::string cmd2 = test::shellQuote(cli()) + " capture --fake --out " +
                           test::shellQuote(out2) + " --frames 2 --quiet --process --calib " +
                           test::shellQuote(path("other.yaml")) + " 2>/dev/null";
  const int st = std::system(cmd2.c_str());
  EXPECT_EQ(WEXITSTATUS(st), 2);
  EXPECT_FALSE(std::filesystem::exists(out2 + "/pairs"));
}

}  // namespace
}  // namespace msstereo
