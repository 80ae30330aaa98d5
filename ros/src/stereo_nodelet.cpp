#include "stereo_nodelet.hpp"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/image_encodings.h>
#include <stereo_msgs/DisparityImage.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>

#include "msstereo/config_file.hpp"
#include "msstereo_ros/messages.hpp"

namespace msstereo_ros {
namespace {

namespace enc = sensor_msgs::image_encodings;
using msstereo::InputError;

double wallNow() {
  return ros::WallTime::now().toSec();
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the calling thread, ms: what publishing costs, which other load does not inflate
// as it does the wall time.
double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

void addText(diagnostic_msgs::DiagnosticStatus& s, const std::string& key, const std::string& v) {
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = v;
  s.values.push_back(kv);
}

void addValue(diagnostic_msgs::DiagnosticStatus& s, const std::string& key, double v) {
  std::ostringstream t;
  t << v;
  addText(s, key, t.str());
}

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// What the rectification of a camera_info pair depends on, to notice when it changes.
std::string fingerprint(const sensor_msgs::CameraInfo& a, const sensor_msgs::CameraInfo& b) {
  std::ostringstream s;
  s.precision(17);
  for (const auto* i : {&a, &b}) {
    s << i->width << 'x' << i->height << ' ' << i->distortion_model;
    for (double v : i->D) s << ' ' << v;
    for (double v : i->K) s << ' ' << v;
    for (double v : i->R) s << ' ' << v;
    for (double v : i->P) s << ' ' << v;
    s << ';';
  }
  return s.str();
}

// RGB as the pipeline wants it: BGR, 8 or 16 bit; NIR: one channel, 8 or 16 bit.
cv::Mat toPipelineImage(const sensor_msgs::ImageConstPtr& msg, bool colour) {
  const bool wide = enc::bitDepth(msg->encoding) == 16;
  const std::string want =
      colour ? (wide ? enc::BGR16 : enc::BGR8) : (wide ? enc::MONO16 : enc::MONO8);
  return cv_bridge::toCvShare(msg, want)->image;
}

}  // namespace

StereoNodelet::StereoNodelet() = default;

StereoNodelet::~StereoNodelet() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  {
    std::lock_guard<std::mutex> lock(out_mutex_);
    out_stop_ = true;
  }
  wake_.notify_all();
  out_wake_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (publisher_.joinable()) publisher_.join();
}

void StereoNodelet::readParameters() {
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  std::string config_path, side = "left";
  pnh.param<std::string>("config", config_path, "");
  // Checked once the parameters and the calibration's gray card are applied: by the Pipeline.
  if (!config_path.empty()) config_ = msstereo::readConfigFile(config_path);
  std::string text;
  if (pnh.getParam("backend", text)) msstereo::parseChoice(text, config_.backend);
  if (pnh.getParam("device", text)) config_.device = text;
  int value = 0;
  if (pnh.getParam("threads", value)) config_.threads = value;
  if (pnh.getParam("max_disparity", value)) config_.max_disparity = value;
  pnh.param<std::string>("rgb_side", side, "left");
  if (side != "left" && side != "right")
    throw InputError("parameter rgb_side must be 'left' or 'right', got '" + side + "'");
  rgb_is_left_ = side == "left";
  pnh.param<std::string>("calib", calib_path_, "");
  pnh.param("approximate_sync", approximate_, false);
  pnh.param("sync_tolerance", tolerance_s_, 0.02);
  pnh.param("no_pair_warning", no_pair_warning_s_, 5.0);
  pnh.param("queue_size", queue_size_, 1);
  pnh.param("delta_d", delta_d_, 1.0 / 16);
  pnh.param<std::string>("ground_frame", ground_frame_, "");
  pnh.param("publish_ground_tf", publish_ground_tf_, true);
  if (!(tolerance_s_ >= 0)) throw InputError("parameter sync_tolerance must be >= 0 seconds");
  if (!(no_pair_warning_s_ > 0)) throw InputError("parameter no_pair_warning must be > 0 seconds");
  if (queue_size_ < 1) throw InputError("parameter queue_size must be >= 1");
  if (!(delta_d_ > 0)) throw InputError("parameter delta_d must be > 0");
}

void StereoNodelet::onInit() {
  try {
    readParameters();
    if (!calib_path_.empty()) {
      const msstereo::StereoCalibration calib =
          msstereo::loadCalibrationPath(calib_path_, cv::Size());
      rect_ = Rectification{msstereo::Rectifier::create(calib, rgb_is_left_), "calib parameter",
                            calib.image_size};
      msstereo::applyCalibrationGrayCard(calib, config_);  // as `msstereo process --calib`
    }
    // Creates the backend now, so a bad backend or device stops the node at start.
    pipeline_ = std::make_unique<msstereo::Pipeline>(config_);
    // With a calibration file the frame size is known: the worker makes the working memory as
    // it starts (work()), so the first frame costs about what the others do.
  } catch (const std::exception& e) {
    // The CLI's message, so a launch file and `msstereo process` report a bad input alike.
    NODELET_FATAL_STREAM("msstereo: error: " << e.what());
    throw;
  }
  matcher_.emplace(approximate_ ? tolerance_s_ : -1.0, 8);
  start_wall_ = wallNow();
  advertise();
  ros::NodeHandle& nh = getNodeHandle();
  rgb_sub_ = nh.subscribe<sensor_msgs::Image>(
      "rgb/image_raw", 5, [this](const sensor_msgs::ImageConstPtr& m) { onImage(Side::kRgb, m); });
  nir_sub_ = nh.subscribe<sensor_msgs::Image>(
      "nir/image_raw", 5, [this](const sensor_msgs::ImageConstPtr& m) { onImage(Side::kNir, m); });
  if (calib_path_.empty()) {
    rgb_info_sub_ = nh.subscribe<sensor_msgs::CameraInfo>(
        "rgb/camera_info", 5,
        [this](const sensor_msgs::CameraInfoConstPtr& m) { onInfo(Side::kRgb, m); });
    nir_info_sub_ = nh.subscribe<sensor_msgs::CameraInfo>(
        "nir/camera_info", 5,
        [this](const sensor_msgs::CameraInfoConstPtr& m) { onInfo(Side::kNir, m); });
  }
  pairing_timer_ = nh.createWallTimer(ros::WallDuration(std::min(0.5, no_pair_warning_s_ / 2)),
                                      &StereoNodelet::checkPairing, this);
  worker_ = std::thread([this] { work(); });
  publisher_ = std::thread([this] { publishLoop(); });
  NODELET_INFO_STREAM("msstereo: " << (approximate_ ? "approximate" : "exact") << " sync of '"
                                   << rgb_sub_.getTopic() << "' and '" << nir_sub_.getTopic()
                                   << "', RGB " << (rgb_is_left_ ? "left" : "right") << ", backend "
                                   << msstereo::toString(config_.backend) << ", calibration from "
                                   << (calib_path_.empty() ? "camera_info" : calib_path_));
}

void StereoNodelet::advertise() {
  ros::NodeHandle& nh = getNodeHandle();
  disparity_pub_ = nh.advertise<stereo_msgs::DisparityImage>("disparity", 1);
  points_pub_ = nh.advertise<sensor_msgs::PointCloud2>("points2", 1);
  depth_pub_ = nh.advertise<sensor_msgs::Image>("depth", 1);
  ndvi_pub_ = nh.advertise<sensor_msgs::Image>("ndvi", 1);
  classes_pub_ = nh.advertise<sensor_msgs::Image>("classes", 1);
  rgb_rect_pub_ = nh.advertise<sensor_msgs::Image>("rgb/image_rect_color", 1);
  rgb_rect_info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("rgb/camera_info_rect", 1);
  nir_rect_pub_ = nh.advertise<sensor_msgs::Image>("nir/image_rect", 1);
  nir_rect_info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("nir/camera_info_rect", 1);
  status_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("status", 5);
  traversability_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("traversability", 1);
  if (publish_ground_tf_) ground_tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
}

std::string StereoNodelet::groundFrame(const std::string& rgb_frame) const {
  if (!ground_frame_.empty()) return ground_frame_;
  return (rgb_frame.empty() ? std::string("msstereo") : rgb_frame) + "_ground";
}

bool StereoNodelet::anySubscriber(bool pipeline_outputs_only) const {
  const bool pipeline = disparity_pub_.getNumSubscribers() + points_pub_.getNumSubscribers() +
                            depth_pub_.getNumSubscribers() + ndvi_pub_.getNumSubscribers() +
                            classes_pub_.getNumSubscribers() +
                            traversability_pub_.getNumSubscribers() >
                        0;
  if (pipeline_outputs_only) return pipeline;
  return pipeline || rgb_rect_pub_.getNumSubscribers() + rgb_rect_info_pub_.getNumSubscribers() +
                             nir_rect_pub_.getNumSubscribers() +
                             nir_rect_info_pub_.getNumSubscribers() >
                         0;
}

void StereoNodelet::onInfo(Side side, const sensor_msgs::CameraInfoConstPtr& msg) {
  std::unique_lock<std::mutex> lock(mutex_);
  (side == Side::kRgb ? rgb_info_ : nir_info_) = msg;
  // Pairs that completed before the camera_infos (they travel on other connections, so a
  // replayed bag's first frames often do) go on now.
  if (waiting_for_info_.empty() || !rgb_info_ || !nir_info_) return;
  for (Job& job : waiting_for_info_) {
    job.rgb_info = rgb_info_;
    job.nir_info = nir_info_;
    enqueue(std::move(job));
  }
  waiting_for_info_.clear();
  lock.unlock();
  wake_.notify_one();
}

void StereoNodelet::onImage(Side side, const sensor_msgs::ImageConstPtr& msg) {
  std::unique_lock<std::mutex> lock(mutex_);
  auto pair = matcher_->add(side, msg, msg->header.stamp.toSec(), wallNow());
  if (!pair) return;
  // Lazy, like stereo_image_proc: nothing is computed while nobody listens.
  if (!anySubscriber(false)) {
    ++lazy_skipped_;
    return;
  }
  Job job{pair->rgb, pair->nir, rgb_info_, nir_info_};
  if (calib_path_.empty() && (!rgb_info_ || !nir_info_)) {
    if (waiting_for_info_.empty()) waiting_since_ = wallNow();
    waiting_for_info_.push_back(std::move(job));
    if (static_cast<int>(waiting_for_info_.size()) > queue_size_) {
      waiting_for_info_.pop_front();
      ++dropped_;
    }
    return;
  }
  enqueue(std::move(job));
  lock.unlock();
  wake_.notify_one();
}

void StereoNodelet::enqueue(Job job) {
  queue_.push_back(std::move(job));
  if (static_cast<int>(queue_.size()) > queue_size_) {
    queue_.pop_front();
    ++dropped_;
    NODELET_WARN_STREAM_THROTTLE(
        2.0, "msstereo: " << dropped_
                          << " frames dropped so far: processing is slower than the cameras "
                             "(queue_size "
                          << queue_size_ << ")");
  }
}

void StereoNodelet::checkPairing(const ros::WallTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = wallNow();
  std::string why = matcher_->whyNoPair(now, start_wall_, no_pair_warning_s_);
  if (why.empty() && !waiting_for_info_.empty() && now - waiting_since_ >= no_pair_warning_s_) {
    why = "pairs are waiting for camera_info on '" +
          (rgb_info_ ? nir_info_sub_.getTopic() : rgb_info_sub_.getTopic()) +
          "' (or give a 'calib' parameter)";
  }
  if (why.empty() || now - last_no_pair_log_ < no_pair_warning_s_) return;
  last_no_pair_log_ = now;
  NODELET_WARN_STREAM("msstereo: " << why << " ('" << rgb_sub_.getTopic() << "', '"
                                   << nir_sub_.getTopic() << "')");
}

void StereoNodelet::work() {
  // On this thread, which runs every frame: prepare() maps in the heap of the thread that calls
  // it (the frames' temporaries), besides the volumes.
  if (rect_) {
    try {
      const auto tp = std::chrono::steady_clock::now();
      pipeline_->prepare(rect_->size);
      prepared_size_ = rect_->size;
      NODELET_INFO_STREAM("msstereo: working memory for "
                          << prepared_size_.width << "x" << prepared_size_.height << " prepared in "
                          << msSince(tp) << " ms");
    } catch (const std::exception& e) {
      // The first frame prepares again (process()); say why this did not.
      NODELET_ERROR_STREAM("msstereo: working memory not prepared: " << e.what());
    }
  }
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    try {
      process(job);
    } catch (const std::exception& e) {
      // One bad frame must not end the node; say what was wrong with it.
      std::lock_guard<std::mutex> lock(mutex_);
      ++refused_;
      NODELET_ERROR_STREAM_THROTTLE(
          1.0, "msstereo: frame at " << job.rgb->header.stamp << " refused: " << e.what());
    }
  }
}

const StereoNodelet::Rectification* StereoNodelet::rectificationFor(const Job& job, cv::Size size) {
  if (!calib_path_.empty()) {
    if (size != rect_->size)
      throw InputError("images on '" + rgb_sub_.getTopic() + "' are " + sizeText(size) +
                       " but the calib parameter '" + calib_path_ + "' is for " +
                       sizeText(rect_->size));
    return &*rect_;
  }
  if (!job.rgb_info || !job.nir_info) {
    NODELET_WARN_STREAM_THROTTLE(
        2.0, "msstereo: waiting for camera_info on '"
                 << (job.rgb_info ? nir_info_sub_.getTopic() : rgb_info_sub_.getTopic())
                 << "' (or give a 'calib' parameter); frame skipped");
    return nullptr;
  }
  const cv::Size info_size(static_cast<int>(job.rgb_info->width),
                           static_cast<int>(job.rgb_info->height));
  if (info_size != size)
    throw InputError("images on '" + rgb_sub_.getTopic() + "' are " + sizeText(size) +
                     " but the camera_info on '" + rgb_info_sub_.getTopic() + "' says " +
                     sizeText(info_size));
  const std::string key = fingerprint(*job.rgb_info, *job.nir_info);
  if (rect_ && rect_->source == key) return &*rect_;
  const auto& left = rgb_is_left_ ? *job.rgb_info : *job.nir_info;
  const auto& right = rgb_is_left_ ? *job.nir_info : *job.rgb_info;
  const std::string left_name = rgb_is_left_ ? rgb_info_sub_.getTopic() : nir_info_sub_.getTopic();
  const std::string right_name = rgb_is_left_ ? nir_info_sub_.getTopic() : rgb_info_sub_.getTopic();
  const msstereo::StereoCalibration calib =
      calibrationFromCameraInfos(left, right, left_name, right_name);
  if (rect_) {
    NODELET_WARN_STREAM("msstereo: camera_info changed (" << sizeText(rect_->size) << " -> "
                                                          << sizeText(calib.image_size)
                                                          << "): rectification reinitialised");
  }
  rect_ = Rectification{msstereo::Rectifier::create(calib, rgb_is_left_), key, calib.image_size};
  return &*rect_;
}

void StereoNodelet::process(const Job& job) {
  const auto t0 = std::chrono::steady_clock::now();
  cv::Mat rgb = toPipelineImage(job.rgb, true), nir = toPipelineImage(job.nir, false);
  if (rgb.size() != nir.size())
    throw InputError("RGB image is " + sizeText(rgb.size()) + " but NIR image is " +
                     sizeText(nir.size()));
  const Rectification* rect = rectificationFor(job, rgb.size());
  if (rect == nullptr) return;
  cv::Mat left, right;
  if (rgb_is_left_) {
    rect->rectifier.rectify(rgb, nir, left, right);
    rgb = left, nir = right;
  } else {
    rect->rectifier.rectify(nir, rgb, left, right);
    nir = left, rgb = right;
  }
  msstereo::StereoGeometry geometry = rect->rectifier.geometry;
  geometry.rgb_is_left = rgb_is_left_;
  const double rectify_ms = msSince(t0);

  // Every output has the RGB stamp and the RGB optical frame, the rectified NIR image and its
  // camera_info too: image_geometry::StereoCameraModel requires both camera_infos in one frame
  // (the right camera's P carries its offset in that frame).
  const std_msgs::Header header = job.rgb->header;
  const std_msgs::Header& nir_header = header;
  sensor_msgs::CameraInfo left_info, right_info;
  rectifiedCameraInfos(geometry, rgb.size(), left_info, right_info);
  sensor_msgs::CameraInfoPtr rgb_info(
      new sensor_msgs::CameraInfo(rgb_is_left_ ? left_info : right_info));
  sensor_msgs::CameraInfoPtr nir_info(
      new sensor_msgs::CameraInfo(rgb_is_left_ ? right_info : left_info));
  rgb_info->header = header;
  nir_info->header = nir_header;
  if (rgb_rect_pub_.getNumSubscribers() > 0)
    rgb_rect_pub_.publish(
        imageMessage(rgb, rgb.depth() == CV_16U ? enc::BGR16 : enc::BGR8, header));
  if (nir_rect_pub_.getNumSubscribers() > 0)
    nir_rect_pub_.publish(
        imageMessage(nir, nir.depth() == CV_16U ? enc::MONO16 : enc::MONO8, nir_header));
  rgb_rect_info_pub_.publish(rgb_info);
  nir_rect_info_pub_.publish(nir_info);

  Output out;
  out.start = t0;
  out.header = header;
  out.geometry = geometry;
  out.status.name = getName() + ": frame";
  out.status.hardware_id = std::string(msstereo::toString(config_.backend)) + ":" + config_.device;
  addValue(out.status, "rectify_ms", rectify_ms);
  if (anySubscriber(true)) {
    if (rgb.size() != prepared_size_) {  // camera_info calibration: known from the first frame
      const auto tp = std::chrono::steady_clock::now();
      pipeline_->prepare(rgb.size());
      prepared_size_ = rgb.size();
      addValue(out.status, "prepare_ms", msSince(tp));
    }
    const auto t1 = std::chrono::steady_clock::now();
    out.result = pipeline_->run(rgb, nir, rgb_is_left_);
    // The traversability step needs the geometry, as in `process`, where it is a stage too; only
    // computed for a subscriber of the grid.
    if (traversability_pub_.getNumSubscribers() > 0) {
      const auto t2 = std::chrono::steady_clock::now();
      msstereo::PipelineResult& r = *out.result;
      r.traversability = msstereo::computeTraversability(
          r.disparity, r.classes, r.sky, r.confidence, geometry, config_.traversability);
      r.timings.push_back({"traversability", msSince(t2)});
    }
    out.pipeline_ms = msSince(t1);
  }
  handOver(std::move(out));
}

void StereoNodelet::handOver(Output out) {
  std::unique_lock<std::mutex> lock(out_mutex_);
  // One frame may be published while the next is computed; a third waits here.
  out_wake_.wait(lock, [this] { return !pending_output_ || out_stop_; });
  if (out_stop_) return;
  pending_output_ = std::move(out);
  lock.unlock();
  out_wake_.notify_all();
}

void StereoNodelet::publishLoop() {
  for (;;) {
    Output out;
    {
      std::unique_lock<std::mutex> lock(out_mutex_);
      out_wake_.wait(lock, [this] { return pending_output_ || out_stop_; });
      if (out_stop_) return;
      out = std::move(*pending_output_);
      pending_output_.reset();
    }
    out_wake_.notify_all();
    try {
      publishOutput(out);
    } catch (const std::exception& e) {
      NODELET_ERROR_STREAM_THROTTLE(1.0, "msstereo: outputs of the frame at "
                                             << out.header.stamp << " not published: " << e.what());
    }
  }
}

void StereoNodelet::publishOutput(Output& out) {
  diagnostic_msgs::DiagnosticStatus& s = out.status;
  if (out.result) {
    const msstereo::PipelineResult& r = *out.result;
    const std_msgs::Header& header = out.header;
    const msstereo::StereoGeometry& geometry = out.geometry;
    // Messages are built first (convert_ms), then handed to roscpp (publish_ms: serialisation
    // for subscribers in other processes; nothing but a pointer for those in the same manager).
    // This runs in its own thread, beside the next frame's pipeline, whose single-threaded
    // stages (mean shift) leave a core free.
    const auto t2 = std::chrono::steady_clock::now();
    const double cpu_start = threadCpuMs();
    stereo_msgs::DisparityImagePtr disparity;
    sensor_msgs::PointCloud2Ptr cloud;
    sensor_msgs::ImagePtr depth, ndvi, classes;
    nav_msgs::OccupancyGridPtr grid;
    std::string built;  // which outputs were converted, for the status (laziness is visible)
    if (disparity_pub_.getNumSubscribers() > 0)
      disparity = disparityMessage(r, geometry, config_.max_disparity, delta_d_, header);
    if (points_pub_.getNumSubscribers() > 0) cloud = cloudMessage(r, geometry, header);
    if (depth_pub_.getNumSubscribers() > 0) depth = depthMessage(r, geometry, header);
    if (ndvi_pub_.getNumSubscribers() > 0) ndvi = imageMessage(r.ndvi, enc::TYPE_32FC1, header);
    if (classes_pub_.getNumSubscribers() > 0) classes = imageMessage(r.classes, enc::MONO8, header);
    std_msgs::Header ground_header = header;
    ground_header.frame_id = groundFrame(header.frame_id);
    if (r.traversability.computed) grid = occupancyGridMessage(r.traversability, ground_header);
    const std::pair<const char*, bool> outputs[] = {
        {"disparity", disparity != nullptr}, {"points2", cloud != nullptr},
        {"depth", depth != nullptr},         {"ndvi", ndvi != nullptr},
        {"classes", classes != nullptr},     {"traversability", grid != nullptr}};
    for (const auto& [name, made] : outputs)
      if (made) built += (built.empty() ? "" : " ") + std::string(name);
    const double convert_ms = msSince(t2);
    const auto t3 = std::chrono::steady_clock::now();
    if (disparity) disparity_pub_.publish(disparity);
    if (cloud) points_pub_.publish(cloud);
    if (depth) depth_pub_.publish(depth);
    if (ndvi) ndvi_pub_.publish(ndvi);
    if (classes) classes_pub_.publish(classes);
    if (grid) {
      traversability_pub_.publish(grid);
      if (ground_tf_)
        ground_tf_->sendTransform(
            groundTransform(r.traversability.ground, header, ground_header.frame_id));
    }
    const double publish_ms = msSince(t3);
    // Of this thread only; the cloud and depth conversions' parallel rows add a little elsewhere.
    const double publish_cpu_ms = threadCpuMs() - cpu_start;
    for (const auto& t : r.timings) addValue(s, t.stage + "_ms", t.milliseconds);
    addValue(s, "pipeline_ms", out.pipeline_ms);
    addValue(s, "convert_ms", convert_ms);
    addValue(s, "publish_ms", publish_ms);
    addValue(s, "convert_publish_cpu_ms", publish_cpu_ms);
    addValue(s, "valid_disparity", cv::countNonZero(r.disparity == r.disparity));
    addValue(s, "superpixels", r.superpixels);
    addText(s, "outputs", built);
    if (r.traversability.computed) {
      addText(s, "ground", r.traversability.ground.method);
      addValue(s, "ground_height_m", r.traversability.ground.height_m);
      addValue(s, "ground_pitch_deg", r.traversability.ground.pitch_deg);
      addValue(s, "obstacles", static_cast<double>(r.traversability.obstacles.size()));
    }
  }
  diagnostic_msgs::DiagnosticArrayPtr status(new diagnostic_msgs::DiagnosticArray);
  status->header = out.header;
  std::lock_guard<std::mutex> lock(mutex_);
  ++processed_;
  addValue(s, "total_ms", msSince(out.start));
  addValue(s, "frames_processed", static_cast<double>(processed_));
  addValue(s, "frames_dropped", static_cast<double>(dropped_));
  addValue(s, "frames_unpaired", static_cast<double>(matcher_->unmatched()));
  addValue(s, "frames_refused", static_cast<double>(refused_));
  addValue(s, "frames_skipped_no_subscriber", static_cast<double>(lazy_skipped_));
  s.level = dropped_ > 0 ? diagnostic_msgs::DiagnosticStatus::WARN
                         : diagnostic_msgs::DiagnosticStatus::OK;
  s.message = dropped_ > 0 ? "frames dropped: processing is slower than the cameras" : "ok";
  status->status.push_back(s);
  status_pub_.publish(status);
}

}  // namespace msstereo_ros
