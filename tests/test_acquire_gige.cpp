// Acquisition against a GigE Vision camera: arv-fake-gv-camera-0.8 serving on 127.0.0.1,
// started and killed by the tests (discovery, feature set-up, paired recording, a camera that
// disappears during capture, reconnection).
#include <sys/file.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "msstereo/acquisition.hpp"
#include "msstereo/types.hpp"
#include "test_acquire_support.hpp"
#include "test_support.hpp"

namespace msstereo {
namespace {

using test::ChildProcess;

/// Starts a fake GigE camera with a serial unique to this process and test. The fake always
/// serves on the GVCP port 3956 of 127.0.0.1, so tests of parallel test processes take turns
/// through a lock file instead of answering each other's discovery.
class AcquireGige : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    lock_fd_ = ::open("/tmp/msstereo-fake-gige.lock", O_RDWR | O_CREAT, 0666);
    ASSERT_GE(lock_fd_, 0);
    ASSERT_EQ(::flock(lock_fd_, LOCK_EX), 0);
    static int counter = 0;
    serial_ = "MSS" + std::to_string(::getpid() % 100000) + "-" + std::to_string(++counter);
    id_ = "Aravis-Fake-" + serial_;
    startCamera();
  }
  void TearDown() override {
    camera_.reset();                       // killed and reaped even when the test failed
    if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
    TempDirTest::TearDown();
  }

  void startCamera() {
    camera_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{"arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s", serial_},
        path("fake-gv-" + std::to_string(++starts_) + ".log"));
    // Discovery: the camera is usable once Aravis lists it.
    for (int attempt = 0; attempt < 10; ++attempt) {
      for (const auto& c : listCameras(false))
        if (c.id == id_) {
          found_ = c;
          return;
        }
      ASSERT_TRUE(camera_->running()) << test::readText(path("fake-gv-1.log"));
    }
    FAIL() << "arv-fake-gv-camera-0.8 (serial " << serial_ << ") was not discovered";
  }

  std::string writeConfig(const std::string& extra) {
    const std::string file = path("capture.yaml");
    std::ofstream(file) << "rgb_camera: {pixel_format: BayerRG8, width: 64, height: 48}\n"
                           "nir_camera: {pixel_format: Mono8, width: 64, height: 48}\n"
                           "frame_timeout_ms: 500\nbuffers: 4\nsoftware_trigger_frame_rate: 200\n"
                           "pair_tolerance_ms: 40\n"
                        << extra;
    return file;
  }

  int lock_fd_ = -1;
  int starts_ = 0;
  std::string serial_, id_;
  CameraInfo found_;
  std::unique_ptr<ChildProcess> camera_;
};

TEST_F(AcquireGige, DiscoveryFeaturesAndPairedRecordingReadBack) {
  EXPECT_EQ(found_.protocol, "GigEVision");
  EXPECT_EQ(found_.address, "127.0.0.1");
  EXPECT_EQ(found_.serial, serial_);
  AcquisitionConfig config;
  config.rgb = {id_, "BayerRG8", 64, 48, 4321, -1};
  config.nir = {"fake:GNIR", "Mono8", 64, 48, 0, -1};
  config.frame_timeout_ms = 2000;
  config.pair_tolerance_ms = 40;  // a loaded 2-core machine delays the fake's packets
  config.software_trigger_frame_rate = 200;
  std::vector<std::string> notices;
  CameraPair cameras(config, &notices);
  EXPECT_EQ(cameras.feature(true, "TriggerMode"), "On");
  EXPECT_EQ(cameras.feature(true, "TriggerSource"), "Software");
  EXPECT_EQ(cameras.feature(true, "PixelFormat"), "BayerRG8");
  EXPECT_DOUBLE_EQ(cameras.exposure(true), 4321.0);
  cameras.setExposure(true, 2500.0);  // what the exposure loop does each frame
  EXPECT_DOUBLE_EQ(std::stod(cameras.feature(true, "ExposureTimeAbs")), 2500.0);
  for (int i = 0; i < 4; ++i) {
    const FramePair pair = cameras.next();
    ASSERT_EQ(pair.rgb.image.size(), cv::Size(64, 48));
    const PairRecord rec = recordPair(path("pairs"), i, pair, {1, 1, 1}, 1, "png");
    EXPECT_EQ(
        cv::norm(cv::imread(rec.rgb_file, cv::IMREAD_UNCHANGED), pair.rgb.image, cv::NORM_INF),
        0.0);
    EXPECT_EQ(
        cv::norm(cv::imread(rec.nir_file, cv::IMREAD_UNCHANGED), pair.nir.image, cv::NORM_INF),
        0.0);
    EXPECT_DOUBLE_EQ(pair.rgb.exposure_us, 2500.0);
  }
  // Every frame is accounted for: paired, or counted as unpaired (a frame whose partner came
  // too late on this shared machine, or a trigger that was sent again).
  cameras.finish();
  const AcquisitionStats& s = cameras.stats();
  EXPECT_EQ(s.pairs, 4u);
  EXPECT_EQ(s.frames_rgb, s.pairs + s.unpaired_rgb);
  EXPECT_EQ(s.frames_nir, s.pairs + s.unpaired_nir);
}

TEST_F(AcquireGige, CameraKilledDuringCaptureStopsItAndKeepsEveryPair) {
  const std::string out = path("cap");
  ChildProcess capture({MSSTEREO_CLI, "capture", "--rgb-camera", id_, "--nir-camera", "fake:N",
                        "--out", out, "--config", writeConfig("on_camera_lost: stop\n")},
                       path("capture.log"));
  ASSERT_TRUE(test::waitForFile(out + "/pairs/000002.json", 30))
      << test::readText(path("capture.log"));
  camera_->stop(SIGKILL);
  EXPECT_EQ(capture.wait(30), 3) << test::readText(path("capture.log"));
  const std::string log = test::readText(path("capture.log"));
  EXPECT_NE(log.find("RGB camera '" + id_ + "'"), std::string::npos) << log;
  const auto summary = nlohmann::json::parse(test::readText(out + "/capture.json"));
  EXPECT_TRUE(summary["camera_lost"].get<bool>());
  EXPECT_NE(summary["end_reason"].get<std::string>().find("camera lost"), std::string::npos);
  const int recorded = summary["recorded_pairs"].get<int>();
  EXPECT_GE(recorded, 3);
  EXPECT_EQ(test::checkRecordedPairs(out + "/pairs", false), recorded);
}

TEST_F(AcquireGige, WaitPolicyReconnectsWhenTheCameraComesBack) {
  const std::string out = path("cap");
  ChildProcess capture(
      {MSSTEREO_CLI, "capture", "--rgb-camera", id_, "--nir-camera", "fake:N", "--out", out,
       "--frames", "6", "--config", writeConfig("on_camera_lost: wait\nreconnect_timeout_s: 20\n")},
      path("capture.log"));
  ASSERT_TRUE(test::waitForFile(out + "/pairs/000002.json", 30))
      << test::readText(path("capture.log"));
  camera_->stop(SIGKILL);
  ASSERT_TRUE(test::waitForFile(out + "/pairs/000002.json", 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // long enough to be noticed
  startCamera();
  EXPECT_EQ(capture.wait(40), 0) << test::readText(path("capture.log"));
  const std::string log = test::readText(path("capture.log"));
  EXPECT_NE(log.find("cameras back"), std::string::npos) << log;
  const auto summary = nlohmann::json::parse(test::readText(out + "/capture.json"));
  EXPECT_GE(summary["camera_lost_events"].get<int>(), 1);
  EXPECT_EQ(summary["recorded_pairs"].get<int>(), 6);
  EXPECT_EQ(test::checkRecordedPairs(out + "/pairs", false), 6);
}

}  // namespace
}  // namespace msstereo
