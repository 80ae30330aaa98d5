// What the ROS nodelet adds to a frame over `msstereo process` (issue 15: at most 10 % at
// 1280x1024). Both run in this one process, one after the other, on the same rendered scene:
//   BM_ProcessFrame: what `process --calib` does per frame: rectify, Pipeline::run, traversability.
//   BM_NodeletFrame: the same frame through msstereo/StereoNodelet, with every output subscribed
//     in this process, so messages pass as shared pointers (the nodelet-manager, zero-copy case):
//     one pair published, then a wait until every output of that stamp has arrived. Publishing is
//     not overlapped with the next frame here, so this is the latency, an upper bound on the cost
//     per frame of a stream.
// Each reports wall time per frame and the whole process's CPU seconds per frame (cpu_s_frame:
// every thread, the nodelet's worker and publisher included), which a noisy VM disturbs less.
// Needs a running roscore (ROS_MASTER_URI) and MSSTEREO_ROS_BENCH_SCENE, a folder written by
// `msstereo synth` (rgb.png, nir.png, calib.yaml); tools/ros_bench.sh provides both.
#include <benchmark/benchmark.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <cv_bridge/cv_bridge.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/PointCloud2.h>
#include <stereo_msgs/DisparityImage.h>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "msstereo/calibration.hpp"
#include "msstereo/io.hpp"
#include "msstereo/pipeline.hpp"
#include "process_cpu.hpp"
#include "stereo_nodelet.hpp"

namespace {

constexpr int kMaxDisparity = 100;  // the 1280x1024 x 100 case

struct Scene {
  std::string dir;
  cv::Mat rgb, nir;
};

const Scene& scene() {
  static const Scene s = [] {
    const char* dir = std::getenv("MSSTEREO_ROS_BENCH_SCENE");  // checked in main()
    Scene r;
    r.dir = dir;
    r.rgb = msstereo::readImageChecked(r.dir + "/rgb.png", "RGB image");
    r.nir = msstereo::readImageChecked(r.dir + "/nir.png", "NIR image");
    return r;
  }();
  return s;
}

msstereo::Config benchConfig() {
  msstereo::Config config;
  config.max_disparity = kMaxDisparity;
  return config;
}

void BM_ProcessFrame(benchmark::State& state) {
  const Scene& s = scene();
  msstereo::Config config = benchConfig();
  const msstereo::StereoCalibration calib =
      msstereo::loadCalibrationPath(s.dir + "/calib.yaml", s.rgb.size());
  msstereo::applyCalibrationGrayCard(calib, config);
  const msstereo::Rectifier rectifier = msstereo::Rectifier::create(calib, true);
  msstereo::Pipeline pipeline(config);
  cv::Mat left, right;
  rectifier.rectify(s.rgb, s.nir, left, right);
  pipeline.run(left, right, true);  // first frame (buffers, kernels) not timed, as in the node
  const double cpu0 = msstereo_bench::processCpuSeconds();
  for (auto _ : state) {
    rectifier.rectify(s.rgb, s.nir, left, right);
    msstereo::PipelineResult r = pipeline.run(left, right, true);
    msstereo::addTraversability(r, rectifier.geometry, config.traversability);
    benchmark::DoNotOptimize(r.disparity.data);
  }
  state.counters["cpu_s_frame"] =
      (msstereo_bench::processCpuSeconds() - cpu0) / static_cast<double>(state.iterations());
}

// Subscribes in this process to every output of the nodelet and counts, per output, the
// messages that carry `stamp`.
class OutputWaiter {
 public:
  explicit OutputWaiter(ros::NodeHandle& nh) {
    add<stereo_msgs::DisparityImage>(nh, "disparity");
    add<sensor_msgs::PointCloud2>(nh, "points2");
    add<sensor_msgs::Image>(nh, "depth");
    add<sensor_msgs::Image>(nh, "ndvi");
    add<sensor_msgs::Image>(nh, "classes");
    add<nav_msgs::OccupancyGrid>(nh, "traversability");
    add<sensor_msgs::Image>(nh, "rgb/image_rect_color");
    add<sensor_msgs::CameraInfo>(nh, "rgb/camera_info_rect");
    add<sensor_msgs::Image>(nh, "nir/image_rect");
    add<sensor_msgs::CameraInfo>(nh, "nir/camera_info_rect");
    add<diagnostic_msgs::DiagnosticArray>(nh, "status");
  }
  void expect(ros::Time stamp) {
    std::lock_guard<std::mutex> lock(mutex_);
    stamp_ = stamp;
    arrived_ = 0;
  }
  // A condition variable, not polling: a polling loop's wake-ups would count as the nodelet's CPU.
  bool wait(double timeout_s) {
    std::unique_lock<std::mutex> lock(mutex_);
    return arrived_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                [this] { return arrived_ == static_cast<int>(subs_.size()); });
  }
  bool connected() const {
    for (const auto& sub : subs_)
      if (sub.getNumPublishers() == 0) return false;
    return true;
  }

 private:
  template <class M>
  void add(ros::NodeHandle& nh, const std::string& topic) {
    subs_.push_back(nh.subscribe<M>(topic, 2, [this](const boost::shared_ptr<const M>& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (m->header.stamp == stamp_ && ++arrived_ == static_cast<int>(subs_.size()))
        arrived_cv_.notify_all();
    }));
  }
  std::vector<ros::Subscriber> subs_;
  std::mutex mutex_;
  std::condition_variable arrived_cv_;
  ros::Time stamp_;
  int arrived_ = 0;
};

sensor_msgs::ImagePtr imageMessage(const cv::Mat& image, const char* encoding, ros::Time stamp,
                                   const char* frame) {
  std_msgs::Header header;
  header.stamp = stamp;
  header.frame_id = frame;
  return cv_bridge::CvImage(header, encoding, image).toImageMsg();
}

void BM_NodeletFrame(benchmark::State& state) {
  const Scene& s = scene();
  ros::NodeHandle nh;
  ros::param::set("/msstereo_bench/calib", s.dir + "/calib.yaml");
  ros::param::set("/msstereo_bench/max_disparity", kMaxDisparity);
  ros::param::set("/msstereo_bench/publish_ground_tf", false);
  msstereo_ros::StereoNodelet nodelet;
  nodelet.init("/msstereo_bench", {}, {});
  OutputWaiter waiter(nh);
  ros::Publisher rgb_pub = nh.advertise<sensor_msgs::Image>("rgb/image_raw", 2);
  ros::Publisher nir_pub = nh.advertise<sensor_msgs::Image>("nir/image_raw", 2);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!waiter.connected() || rgb_pub.getNumSubscribers() == 0 ||
         nir_pub.getNumSubscribers() == 0) {
    if (std::chrono::steady_clock::now() > end) {
      state.SkipWithError("the nodelet's topics did not connect within 30 s");
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  uint32_t frame = 0;
  const auto send = [&] {
    const ros::Time stamp(1000 + ++frame, 0);
    waiter.expect(stamp);
    rgb_pub.publish(imageMessage(s.rgb, "bgr8", stamp, "rgb_optical"));
    nir_pub.publish(imageMessage(s.nir, "mono8", stamp, "nir_optical"));
    return waiter.wait(120);
  };
  if (!send()) {  // the first frame, not timed (as BM_ProcessFrame's)
    state.SkipWithError("the nodelet's outputs of the first frame did not arrive within 120 s");
    return;
  }
  const double cpu0 = msstereo_bench::processCpuSeconds();
  for (auto _ : state) {
    if (!send()) {
      state.SkipWithError("a frame's outputs did not arrive within 120 s");
      return;
    }
  }
  state.counters["cpu_s_frame"] =
      (msstereo_bench::processCpuSeconds() - cpu0) / static_cast<double>(state.iterations());
}

BENCHMARK(BM_ProcessFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);
BENCHMARK(BM_NodeletFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "msstereo_ros_bench", ros::init_options::NoSigintHandler);
  if (std::getenv("MSSTEREO_ROS_BENCH_SCENE") == nullptr) {
    std::fprintf(stderr,
                 "msstereo_ros_bench: MSSTEREO_ROS_BENCH_SCENE (a `msstereo synth` folder) is not "
                 "set (run tools/ros_bench.sh)\n");
    return 2;
  }
  if (!ros::master::check()) {
    std::fprintf(stderr,
                 "msstereo_ros_bench: no roscore at ROS_MASTER_URI (run tools/ros_bench.sh)\n");
    return 2;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  spinner.stop();
  ros::shutdown();
  return 0;
}
