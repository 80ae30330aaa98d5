// Acquisition of synchronized RGB/NIR pairs from two GenICam cameras through Aravis (USB3 Vision,
// GigE Vision, and Aravis's fake cameras): trigger set-up, pixel-format conversion, pairing by
// timestamp, recording. Aravis stays behind this header (no glib types here).
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "msstereo/exposure_control.hpp"
#include "msstereo/gray_card.hpp"

namespace msstereo {

/// GenICam feature names and values of the trigger set-up. SFNC names by default; vendors differ,
/// so every one can be changed in the capture config (section `features`).
struct TriggerFeatures {
  std::string line_selector = "LineSelector";
  std::string line_mode = "LineMode";
  std::string line_source = "LineSource";
  std::string trigger_selector = "TriggerSelector";
  std::string trigger_mode = "TriggerMode";
  std::string trigger_source = "TriggerSource";
  std::string trigger_activation = "TriggerActivation";
  std::string trigger_software = "TriggerSoftware";
  std::string frame_rate = "AcquisitionFrameRate";
  std::string frame_rate_enable = "AcquisitionFrameRateEnable";
  std::string frame_start = "FrameStart";        ///< TriggerSelector value
  std::string strobe_line = "Line1";             ///< master's output line (flash/strobe)
  std::string strobe_source = "ExposureActive";  ///< what drives that line
  std::string input_line = "Line0";              ///< slave's trigger input line
  std::string activation = "RisingEdge";
};

/// One camera: Aravis device id (as `msstereo cameras` lists it; "fake:NAME" opens an in-process
/// fake camera with serial NAME), and optional image settings (0 / empty = leave as is).
struct CameraSettings {
  std::string id;
  std::string pixel_format;  ///< e.g. BayerRG8, RGB8, Mono8, Mono12, Mono16
  int width = 0, height = 0;
  double exposure_us = 0;  ///< start exposure (0: the camera's current one)
  double gain = -1;        ///< -1: leave as is
};

/// Everything `msstereo capture --config` can set (defaults = no file).
struct AcquisitionConfig {
  CameraSettings rgb, nir;
  /// software: the host triggers both cameras each frame (TriggerSource = Software);
  /// hardware: the master free-runs at frame_rate and its strobe line triggers the other.
  std::string trigger = "software";
  std::string master = "rgb";  ///< hardware trigger: which camera free-runs (rgb | nir)
  double frame_rate = 10.0;    ///< hardware trigger: master's rate (frames per second)
  /// Software trigger: written to the frame-rate feature when > 0. Cameras that poll for a
  /// trigger once per frame period (Aravis's fake cameras: 25 fps by default) answer a trigger up
  /// to one period late; a high rate keeps both cameras' frames within the pair tolerance.
  double software_trigger_frame_rate = 0.0;
  TriggerFeatures features;
  /// Frames of the two cameras belong together when their timestamps differ by at most this.
  double pair_tolerance_ms = 20.0;
  /// Which timestamp pairs frames: system (host arrival, one clock for both cameras) or device
  /// (camera clocks; only when they are synchronised, e.g. PTP).
  std::string timestamp = "system";
  double frame_timeout_ms = 1000.0;     ///< longer without a frame: the camera counts as lost
  std::string on_camera_lost = "stop";  ///< stop | wait (reopen until reconnect_timeout_s)
  double reconnect_timeout_s = 10.0;
  int buffers = 8;                   ///< stream buffers per camera
  std::string image_format = "png";  ///< recorded images: png | tiff (both lossless)
  ExposureConfig exposure;
  GrayCardConfig gray_card;
};

/// Loads a capture config YAML on top of the defaults (sections rgb_camera, nir_camera,
/// features, exposure, gray_card; see README "Acquisition"). InputError names the file and key.
AcquisitionConfig loadAcquisitionConfig(const std::string& path);

/// A camera failed during capture (not answering, gone from the network).
class CameraLostError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One image as delivered, converted to OpenCV order: CV_8UC3/CV_16UC3 BGR or CV_8UC1/CV_16UC1.
struct Frame {
  cv::Mat image;
  std::uint64_t timestamp_ns = 0;         ///< the one used for pairing
  std::uint64_t device_timestamp_ns = 0;  ///< camera clock
  std::uint64_t system_timestamp_ns = 0;  ///< host clock at arrival
  std::uint64_t frame_id = 0;
  std::string pixel_format;  ///< as the camera sent it
  double exposure_us = 0, gain = 0;
};

struct FramePair {
  Frame rgb, nir;
};

/// Counters of an acquisition, reported in the status line and capture.json.
struct AcquisitionStats {
  std::uint64_t frames_rgb = 0, frames_nir = 0;      ///< complete frames received
  std::uint64_t dropped_rgb = 0, dropped_nir = 0;    ///< incomplete/failed buffers, timeouts
  std::uint64_t unpaired_rgb = 0, unpaired_nir = 0;  ///< complete, but no partner in tolerance
  std::uint64_t pairs = 0;
};

/// Converts an image buffer of a GenICam pixel format (name as in the PFNC: Mono8, Mono10,
/// Mono12, Mono16, RGB8, BGR8, Bayer{RG,GR,GB,BG}{8,10,12,16}) to an OpenCV image: Bayer is
/// debayered to BGR, RGB8 reordered to BGR, 10/12-bit values (unpacked, little-endian 16-bit
/// words) are scaled to the full 16-bit range so that 16-bit files use the whole scale.
/// InputError for other formats or a buffer shorter than width*height*bytes per pixel.
cv::Mat convertPixels(const std::string& pixel_format, const void* data, std::size_t size,
                      int width, int height);

/// Pairs frames of the two cameras by timestamp: the oldest waiting frames of both are compared;
/// within the tolerance they form a pair, otherwise the older one can never be paired (timestamps
/// increase) and is counted as unpaired and discarded. Never mixes frames outside the tolerance.
class FramePairer {
 public:
  explicit FramePairer(double tolerance_ms, std::size_t max_waiting = 16);
  /// Adds a frame; returns a pair when one is complete.
  std::optional<FramePair> push(bool is_rgb, Frame frame);
  /// Counts the frames still waiting as unpaired (end of capture).
  void finish();
  const AcquisitionStats& stats() const { return stats_; }
  AcquisitionStats& stats() { return stats_; }

 private:
  std::optional<FramePair> match();
  std::uint64_t tolerance_ns_;
  std::size_t max_waiting_;
  std::deque<Frame> rgb_, nir_;
  AcquisitionStats stats_;
};

/// One camera Aravis sees.
struct CameraInfo {
  std::string id, vendor, model, serial, protocol, address;
};

/// Cameras on every Aravis interface (USB3 Vision, GigE Vision; with `include_fake` also the
/// in-process fake interface).
std::vector<CameraInfo> listCameras(bool include_fake);

/// The RGB and NIR cameras, configured for paired acquisition. Not thread-safe.
class CameraPair {
 public:
  /// Opens both cameras (InputError listing the cameras found when one is missing), applies the
  /// settings and the trigger set-up, starts the streams. Optional features a camera lacks are
  /// skipped with one notice line each on `notices`.
  CameraPair(const AcquisitionConfig& config, std::vector<std::string>* notices = nullptr);
  ~CameraPair();
  CameraPair(const CameraPair&) = delete;
  CameraPair& operator=(const CameraPair&) = delete;

  /// The next synchronized pair. Throws CameraLostError when a camera stops answering for
  /// longer than frame_timeout_ms (the message names it and says what happened).
  FramePair next();

  /// Writes the exposure (microseconds; clamped to the camera's range) of one camera.
  void setExposure(bool rgb, double exposure_us);
  /// The camera's exposure range in microseconds.
  std::pair<double, double> exposureRange(bool rgb) const;
  double exposure(bool rgb) const;

  /// Reads a feature of one camera as a string (for checks and metadata); empty when absent.
  std::string feature(bool rgb, const std::string& name) const;

  /// Stops both streams and closes the cameras, then opens and configures them again
  /// (on_camera_lost = wait). Throws like the constructor when a camera is still missing.
  void reopen();

  const AcquisitionStats& stats() const;
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Metadata of a recorded pair.
struct PairRecord {
  std::uint64_t index = 0;
  std::string rgb_file, nir_file, metadata_file;  ///< final paths
};

/// Writes a pair into `dir`: NNNNNN_rgb.EXT, NNNNNN_nir.EXT (lossless PNG or TIFF, 16 bit when
/// the frame is) and NNNNNN.json (timestamps, frame ids, pixel formats, exposure, gain, gray-card
/// gains), each written under a temporary name and renamed; the metadata file comes last, so a
/// pair whose .json exists is complete.
PairRecord recordPair(const std::string& dir, std::uint64_t index, const FramePair& pair,
                      const std::vector<double>& rgb_gains, double nir_gain,
                      const std::string& image_format);

/// Set by SIGINT/SIGTERM during runCapture (the handler only sets this flag).
std::atomic<bool>& captureStopRequested();

/// What `msstereo capture` does, as a function.
struct CaptureRequest {
  AcquisitionConfig config;
  std::string out_dir;
  int frames = 0;                    ///< 0 = until stopped
  std::string calib_path;            ///< rectification for --process (empty: none)
  bool process = false;              ///< run the pipeline per pair into out_dir/frames/NNNNNN/
  std::string pipeline_config;       ///< YAML for the pipeline (empty: defaults)
  std::vector<std::string> outputs;  ///< --process: each frame's files (selectOutputs; empty = all)
  double focal_px = 0, baseline_m = 0;  ///< --process without --calib: pairs are rectified
  int max_disparity = 0;                ///< 0: the pipeline config's
  bool rgb_is_left = true;
  bool quiet = false;
  bool handle_signals = true;  ///< install the SIGINT/SIGTERM handler
};

struct CaptureResult {
  AcquisitionStats stats;
  std::uint64_t recorded = 0;
  std::string end_reason;  ///< "frames", "interrupted", "camera lost: ..."
  bool camera_lost = false;
};

/// Opens the pair, records pairs until `frames` are written, a signal arrives or a camera is
/// lost (per on_camera_lost), with the exposure loop and gray-card gains per pair, a live status
/// line on stderr, and DIR/capture.json (config, counters, end reason) at the end.
CaptureResult runCapture(const CaptureRequest& request);

}  // namespace msstereo
