// One Aravis camera: open by id (or an in-process fake), feature access by name, stream buffers
// converted to frames, and the "control lost" signal turned into CameraLostError.
#include "acquire/aravis_camera.hpp"

#include <arv.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include "msstereo/types.hpp"

namespace msstereo::detail {
namespace {

constexpr const char* kFakePrefix = "fake:";

/// Takes ownership of a GError and returns its message ("" for none).
std::string takeError(GError*& error) {
  if (!error) return "";
  std::string message = error->message ? error->message : "unknown error";
  g_clear_error(&error);
  return message;
}

std::string cameraList() {
  const auto cameras = listCameras(true);
  if (cameras.empty()) return "no cameras found";
  std::string s = "cameras found:";
  for (const auto& c : cameras) s += " '" + c.id + "'";
  return s;
}

}  // namespace

struct AravisCamera::Impl {
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong lost_handler = 0;
  std::atomic<bool> lost{false};
  // Read once per start / write instead of once per frame (a register read each on GigE).
  std::string pixel_format;
  double exposure_us = 0, gain = 0;
  double exposure_min = 0, exposure_max = 0;  // read once, not with every exposure write

  static void onControlLost(ArvDevice*, gpointer self) {
    static_cast<Impl*>(self)->lost.store(true);
  }
  ArvDevice* device() const { return arv_camera_get_device(camera); }
  ArvGcFeatureNode* node(const std::string& name) const {
    ArvGcNode* n = arv_device_get_feature(device(), name.c_str());
    return n && ARV_IS_GC_FEATURE_NODE(n) ? ARV_GC_FEATURE_NODE(n) : nullptr;
  }
};

AravisCamera::AravisCamera(const std::string& id, const std::string& role)
    : impl_(std::make_unique<Impl>()), id_(id), role_(role) {
  GError* error = nullptr;
  if (id.rfind(kFakePrefix, 0) == 0) {
    // A fresh fake device per camera, each with its own serial, so the pair is two cameras.
    ArvDevice* device =
        arv_fake_device_new(id.substr(std::string(kFakePrefix).size()).c_str(), &error);
    if (device) {
      impl_->camera = arv_camera_new_with_device(device, &error);
      g_object_unref(device);
    }
  } else {
    // Opened by name without a fresh device list, a GigE camera is found by Aravis's own
    // discovery but then streams nothing to this host (seen with arv-fake-gv-camera-0.8 on
    // 127.0.0.1); opening after an update of the list streams normally.
    arv_update_device_list();
    impl_->camera = arv_camera_new(id.c_str(), &error);
  }
  if (!impl_->camera) {
    const std::string why = takeError(error);
    throw InputError(role + " camera '" + id + "' not found or not openable (" + why + "); " +
                     cameraList());
  }
  g_clear_error(&error);
  impl_->lost_handler = g_signal_connect(impl_->device(), "control-lost",
                                         G_CALLBACK(&Impl::onControlLost), impl_.get());
}

AravisCamera::~AravisCamera() {
  stopStream();
  if (impl_->camera) {
    if (impl_->lost_handler) g_signal_handler_disconnect(impl_->device(), impl_->lost_handler);
    g_object_unref(impl_->camera);
  }
}

bool AravisCamera::hasFeature(const std::string& name) const {
  GError* error = nullptr;
  const bool available =
      arv_camera_is_feature_available(impl_->camera, name.c_str(), &error) && impl_->node(name);
  g_clear_error(&error);
  return available;
}

void AravisCamera::setString(const std::string& name, const std::string& value) {
  ArvGcFeatureNode* node = impl_->node(name);
  if (!node) throw InputError(role_ + " camera '" + id_ + "' has no feature '" + name + "'");
  GError* error = nullptr;
  arv_gc_feature_node_set_value_from_string(node, value.c_str(), &error);
  if (error)
    throw InputError(role_ + " camera '" + id_ + "': cannot set " + name + " = " + value + " (" +
                     takeError(error) + ")");
}

void AravisCamera::setFloat(const std::string& name, double value) {
  std::ostringstream s;
  s.precision(12);
  s << value;
  setString(name, s.str());
}

void AravisCamera::execute(const std::string& name) {
  GError* error = nullptr;
  arv_camera_execute_command(impl_->camera, name.c_str(), &error);
  if (error)
    throw CameraLostError(role_ + " camera '" + id_ + "' did not execute " + name + " (" +
                          takeError(error) + ")");
}

std::string AravisCamera::get(const std::string& name) const {
  ArvGcFeatureNode* node = impl_->node(name);
  if (!node) return "";
  GError* error = nullptr;
  const char* value = arv_gc_feature_node_get_value_as_string(node, &error);
  const std::string text = value && !error ? value : "";
  g_clear_error(&error);
  return text;
}

void AravisCamera::setOptional(const std::string& name, const std::string& value,
                               std::vector<std::string>* notices) {
  if (name.empty()) return;
  if (!hasFeature(name)) {
    if (notices)
      notices->push_back(role_ + " camera '" + id_ + "' has no feature " + name + "; skipped (" +
                         name + " = " + value + ")");
    return;
  }
  setString(name, value);
}

void AravisCamera::applySettings(const CameraSettings& settings) {
  GError* error = nullptr;
  if (settings.width > 0 || settings.height > 0) {
    int x = 0, y = 0, w = 0, h = 0;
    arv_camera_get_region(impl_->camera, &x, &y, &w, &h, &error);
    if (!error)
      arv_camera_set_region(impl_->camera, 0, 0, settings.width > 0 ? settings.width : w,
                            settings.height > 0 ? settings.height : h, &error);
    if (error)
      throw InputError(role_ + " camera '" + id_ + "': cannot set the image size " +
                       std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                       " (" + takeError(error) + ")");
  }
  if (!settings.pixel_format.empty()) {
    arv_camera_set_pixel_format_from_string(impl_->camera, settings.pixel_format.c_str(), &error);
    if (error || get("PixelFormat") != settings.pixel_format) {
      guint n = 0;
      GError* list_error = nullptr;
      const char** formats =
          arv_camera_dup_available_pixel_formats_as_strings(impl_->camera, &n, &list_error);
      std::string available;
      for (guint i = 0; formats && i < n; ++i) available += std::string(i ? ", " : "") + formats[i];
      g_free(formats);
      g_clear_error(&list_error);
      throw InputError(role_ + " camera '" + id_ + "': pixel format '" + settings.pixel_format +
                       "' not accepted (" + takeError(error) + "); available: " + available);
    }
  }
  if (settings.exposure_us > 0) setExposure(settings.exposure_us);
  if (settings.gain >= 0) {
    arv_camera_set_gain(impl_->camera, settings.gain, &error);
    if (error)
      throw InputError(role_ + " camera '" + id_ + "': cannot set gain " +
                       std::to_string(settings.gain) + " (" + takeError(error) + ")");
  }
}

void AravisCamera::setExposure(double us) {
  const auto [lo, hi] = exposureRange();
  GError* error = nullptr;
  arv_camera_set_exposure_time(impl_->camera, std::clamp(us, lo, hi), &error);
  if (error) {
    // The value is inside the camera's range, so a failure means the camera stopped answering.
    impl_->lost = true;
    throw CameraLostError(role_ + " camera '" + id_ + "' did not accept a new exposure (" +
                          takeError(error) + ")");
  }
  impl_->exposure_us = exposure();
}

double AravisCamera::exposure() const {
  GError* error = nullptr;
  const double value = arv_camera_get_exposure_time(impl_->camera, &error);
  g_clear_error(&error);
  return value;
}

std::pair<double, double> AravisCamera::exposureRange() const {
  if (impl_->exposure_max > 0) return {impl_->exposure_min, impl_->exposure_max};
  GError* error = nullptr;
  double lo = 0, hi = 0;
  arv_camera_get_exposure_time_bounds(impl_->camera, &lo, &hi, &error);
  if (error)
    throw InputError(role_ + " camera '" + id_ + "' has no exposure time (" + takeError(error) +
                     ")");
  impl_->exposure_min = lo;
  impl_->exposure_max = hi;
  return {lo, hi};
}

double AravisCamera::gain() const {
  GError* error = nullptr;
  const double value = arv_camera_get_gain(impl_->camera, &error);
  g_clear_error(&error);
  return value;
}

void AravisCamera::startStream(int buffers) {
  GError* error = nullptr;
  impl_->pixel_format = get("PixelFormat");
  impl_->exposure_us = exposure();
  impl_->gain = gain();
  impl_->stream = arv_camera_create_stream(impl_->camera, nullptr, nullptr, &error);
  if (!impl_->stream)
    throw InputError(role_ + " camera '" + id_ + "': cannot open a stream (" + takeError(error) +
                     ")");
  const guint payload = arv_camera_get_payload(impl_->camera, &error);
  if (error) throw InputError(role_ + " camera '" + id_ + "': " + takeError(error));
  for (int i = 0; i < std::max(2, buffers); ++i)
    arv_stream_push_buffer(impl_->stream, arv_buffer_new(payload, nullptr));
  arv_camera_start_acquisition(impl_->camera, &error);
  if (error)
    throw InputError(role_ + " camera '" + id_ + "': cannot start acquisition (" +
                     takeError(error) + ")");
}

void AravisCamera::stopStream() {
  if (!impl_->stream) return;
  GError* error = nullptr;
  // A lost camera would only time out on the command (seconds of GVCP retries).
  if (!impl_->lost) arv_camera_stop_acquisition(impl_->camera, &error);
  g_clear_error(&error);
  g_object_unref(impl_->stream);
  impl_->stream = nullptr;
}

void AravisCamera::trigger(const std::string& command_feature) {
  if (impl_->lost) throw CameraLostError(role_ + " camera '" + id_ + "' lost its connection");
  GError* error = nullptr;
  if (command_feature.empty() || command_feature == "TriggerSoftware")
    arv_camera_software_trigger(impl_->camera, &error);
  else
    arv_camera_execute_command(impl_->camera, command_feature.c_str(), &error);
  if (error) {
    impl_->lost = true;
    throw CameraLostError(role_ + " camera '" + id_ + "' did not accept the software trigger (" +
                          takeError(error) + ")");
  }
}

std::optional<Frame> AravisCamera::pop(double timeout_ms, std::uint64_t& dropped) {
  const gint64 deadline = g_get_monotonic_time() + static_cast<gint64>(timeout_ms * 1000.0);
  {
    if (impl_->lost) throw CameraLostError(role_ + " camera '" + id_ + "' lost its connection");
    const gint64 left = deadline - g_get_monotonic_time();
    if (left <= 0) return std::nullopt;
    ArvBuffer* buffer = arv_stream_timeout_pop_buffer(impl_->stream, static_cast<guint64>(left));
    if (!buffer) return std::nullopt;
    if (arv_buffer_get_status(buffer) != ARV_BUFFER_STATUS_SUCCESS) {
      ++dropped;
      arv_stream_push_buffer(impl_->stream, buffer);
      return std::nullopt;
    }
    Frame frame;
    int x = 0, y = 0, w = 0, h = 0;
    arv_buffer_get_image_region(buffer, &x, &y, &w, &h);
    size_t size = 0;
    const void* data = arv_buffer_get_image_data(buffer, &size);
    frame.pixel_format = impl_->pixel_format;
    try {
      frame.image = convertPixels(frame.pixel_format, data, size, w, h);
    } catch (...) {
      arv_stream_push_buffer(impl_->stream, buffer);
      throw;
    }
    frame.device_timestamp_ns = arv_buffer_get_timestamp(buffer);
    frame.system_timestamp_ns = arv_buffer_get_system_timestamp(buffer);
    frame.frame_id = arv_buffer_get_frame_id(buffer);
    arv_stream_push_buffer(impl_->stream, buffer);
    frame.exposure_us = impl_->exposure_us;
    frame.gain = impl_->gain;
    return frame;
  }
}

bool AravisCamera::lost() const {
  return impl_->lost;
}

}  // namespace msstereo::detail
