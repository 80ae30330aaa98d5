// msstereo/StereoNodelet: the whole pipeline behind ROS topics (README, "ROS"). Image callbacks
// only pair frames and queue them; one worker thread rectifies, runs the pipeline and publishes,
// so a slow frame never blocks the subscribers and dropped frames can be counted.
#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/transform_broadcaster.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "msstereo/calibration.hpp"
#include "msstereo/config.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo_ros/pair_matcher.hpp"

namespace msstereo_ros {

class StereoNodelet : public nodelet::Nodelet {
 public:
  StereoNodelet();
  ~StereoNodelet() override;

 private:
  struct Job {
    sensor_msgs::ImageConstPtr rgb, nir;
    sensor_msgs::CameraInfoConstPtr rgb_info, nir_info;  ///< latest when the pair completed
  };
  // The rectification in use and what it was made from (to notice a changed camera_info).
  struct Rectification {
    msstereo::Rectifier rectifier;
    std::string source;  ///< "calib parameter" or the camera_info fingerprint
    cv::Size size;
  };

  // A processed frame on its way from the worker to the publisher thread.
  struct Output {
    std::optional<msstereo::PipelineResult> result;  ///< empty: only rectified images wanted
    msstereo::StereoGeometry geometry;
    std_msgs::Header header;
    diagnostic_msgs::DiagnosticStatus status;
    double pipeline_ms = 0;
    std::chrono::steady_clock::time_point start;
  };

  void onInit() override;
  void handOver(Output out);
  void publishLoop();
  void publishOutput(Output& out);
  void readParameters();
  void advertise();
  void onImage(Side side, const sensor_msgs::ImageConstPtr& msg);
  void onInfo(Side side, const sensor_msgs::CameraInfoConstPtr& msg);
  void enqueue(Job job);  ///< with mutex_ held; drops the oldest beyond queue_size
  void checkPairing(const ros::WallTimerEvent&);
  void work();
  void process(const Job& job);
  /// The rectification for this frame, rebuilt when the camera_infos change; null (after a log
  /// line saying why) when the frame must be refused.
  const Rectification* rectificationFor(const Job& job, cv::Size size);
  bool anySubscriber(bool pipeline_outputs_only) const;
  /// The traversability grid's frame: the ground_frame parameter, or `rgb_frame` + "_ground".
  std::string groundFrame(const std::string& rgb_frame) const;

  // Parameters.
  msstereo::Config config_;
  bool rgb_is_left_ = true;
  std::string calib_path_;
  bool approximate_ = false;
  double tolerance_s_ = 0.02;
  double no_pair_warning_s_ = 5.0;
  int queue_size_ = 1;
  double delta_d_ = 1.0 / 16;
  std::string ground_frame_;  ///< empty: the RGB frame_id + "_ground"
  bool publish_ground_tf_ = true;

  std::unique_ptr<msstereo::Pipeline> pipeline_;
  cv::Size prepared_size_;  // the size Pipeline::prepare last made the working memory for
  std::optional<Rectification> rect_;
  ros::Subscriber rgb_sub_, nir_sub_, rgb_info_sub_, nir_info_sub_;
  ros::Publisher disparity_pub_, points_pub_, depth_pub_, ndvi_pub_, classes_pub_, rgb_rect_pub_,
      rgb_rect_info_pub_, nir_rect_pub_, nir_rect_info_pub_, status_pub_, traversability_pub_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> ground_tf_;
  ros::WallTimer pairing_timer_;

  std::mutex mutex_;  // guards everything below
  std::condition_variable wake_;
  std::optional<PairMatcher<sensor_msgs::ImageConstPtr>> matcher_;
  sensor_msgs::CameraInfoConstPtr rgb_info_, nir_info_;
  std::deque<Job> queue_;
  std::deque<Job> waiting_for_info_;  ///< pairs (up to queue_size) while a camera_info is missing
  double waiting_since_ = 0;
  bool stop_ = false;
  double start_wall_ = 0, last_no_pair_log_ = -1e300;
  std::size_t processed_ = 0, dropped_ = 0, refused_ = 0, lazy_skipped_ = 0;
  std::thread worker_;

  std::mutex out_mutex_;  // guards the two below
  std::condition_variable out_wake_;
  std::optional<Output> pending_output_;
  bool out_stop_ = false;
  std::thread publisher_;
};

}  // namespace msstereo_ros
