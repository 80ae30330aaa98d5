// One Aravis camera with its stream (internal to host/acquire; glib types stay in the .cpp).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "msstereo/acquisition.hpp"

namespace msstereo::detail {

class AravisCamera {
 public:
  /// Opens `id` ("fake:NAME": a new in-process fake camera with serial NAME). `role` ("RGB" or
  /// "NIR") is used in messages. InputError listing the cameras found when it does not open.
  AravisCamera(const std::string& id, const std::string& role);
  ~AravisCamera();
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  const std::string& role() const { return role_; }
  const std::string& id() const { return id_; }

  bool hasFeature(const std::string& name) const;
  /// Feature writes: InputError naming camera, feature and value when the camera rejects it.
  void setString(const std::string& name, const std::string& value);
  void setFloat(const std::string& name, double value);
  void execute(const std::string& name);
  /// The feature's value as text ("" when absent).
  std::string get(const std::string& name) const;

  /// Writes `value` to feature `name` when the camera has it, else appends a notice (optional
  /// features of the trigger set-up).
  void setOptional(const std::string& name, const std::string& value,
                   std::vector<std::string>* notices);

  /// Region, pixel format, exposure, gain of `settings`.
  void applySettings(const CameraSettings& settings);

  void setExposure(double us);
  double exposure() const;
  std::pair<double, double> exposureRange() const;
  double gain() const;

  void startStream(int buffers);
  void stopStream();

  /// Software trigger; CameraLostError when the camera does not answer.
  void trigger(const std::string& command_feature);

  /// The next buffer within `timeout_ms`: a converted frame, or nothing on a timeout or an
  /// incomplete buffer (counted in `dropped`). CameraLostError once the device reported the
  /// control connection lost.
  std::optional<Frame> pop(double timeout_ms, std::uint64_t& dropped);

  /// The device reported its control connection lost (GigE heartbeat failure, USB unplug).
  bool lost() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string id_, role_;
};

}  // namespace msstereo::detail
