// The capture config YAML (msstereo capture --config): any subset of the keys; an unknown key
// or a value of the wrong type is an error naming the file and the key.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>
#include <type_traits>

#include "io/yaml_file.hpp"
#include "msstereo/acquisition.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

class Reader {
 public:
  Reader(std::string path, YAML::Node node, std::string prefix)
      : path_(std::move(path)), node_(std::move(node)), prefix_(std::move(prefix)) {
    if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
      throw InputError("capture config '" + path_ +
                       "': " + (prefix_.empty() ? "the top level" : "'" + prefix_ + "'") +
                       " must be a mapping of keys");
  }
  template <class T>
  void get(const std::string& key, T& value) {
    known_.insert(key);
    if (!node_.IsMap()) return;
    const YAML::Node& n = node_;
    const YAML::Node v = n[key];
    if (!v.IsDefined()) return;
    try {
      value = v.as<T>();
    } catch (const YAML::Exception&) {
      throw InputError("capture config '" + path_ + "': '" + full(key) +
                       "' has a value of the wrong type");
    }
    if constexpr (std::is_floating_point_v<T>)
      if (!std::isfinite(value))
        throw InputError("capture config '" + path_ + "': '" + full(key) + "' must be finite");
  }
  /// get() plus a range check: values outside lo..hi crash the camera stack or never end.
  template <class T>
  void get(const std::string& key, T& value, T lo, T hi) {
    get(key, value);
    if (value >= lo && value <= hi) return;
    std::ostringstream text;
    text << "capture config '" << path_ << "': '" << full(key) << "' must be " << lo << " .. " << hi
         << ", got " << value;
    throw InputError(text.str());
  }
  Reader section(const std::string& key) {
    known_.insert(key);
    if (!node_.IsMap()) return Reader(path_, YAML::Node(), full(key));
    const YAML::Node& n = node_;
    const YAML::Node v = n[key];
    return Reader(path_, v.IsDefined() ? v : YAML::Node(), full(key));
  }
  /// Call after every get/section: rejects keys that were not asked for.
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("capture config '" + path_ +
                     "': " + (prefix_.empty() ? "" : "'" + prefix_ + "': ") + what);
  }
  void checkUnknown() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (!known_.count(key))
        throw InputError("capture config '" + path_ + "': unknown key '" + full(key) + "'");
    }
  }

 private:
  std::string full(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  std::string path_;
  YAML::Node node_;
  std::string prefix_;
  std::set<std::string> known_;
};

void readCamera(Reader r, CameraSettings& c) {
  r.get("id", c.id);
  r.get("pixel_format", c.pixel_format);
  r.get("width", c.width, 0, 16384);  // 0: the camera's own
  r.get("height", c.height, 0, 16384);
  r.get("exposure_us", c.exposure_us, 0.0, 1e8);
  r.get("gain", c.gain, -1.0, 1000.0);
  r.checkUnknown();
  // 64 megapixels per frame is above any camera of the rig; beyond it the stream buffers alone
  // exhaust memory.
  if (static_cast<long long>(c.width) * c.height > (1LL << 26))
    r.fail("width x height " + std::to_string(c.width) + "x" + std::to_string(c.height) +
           " is above 64 megapixels");
}

void readFeatures(Reader r, TriggerFeatures& f) {
  r.get("line_selector", f.line_selector);
  r.get("line_mode", f.line_mode);
  r.get("line_source", f.line_source);
  r.get("trigger_selector", f.trigger_selector);
  r.get("trigger_mode", f.trigger_mode);
  r.get("trigger_source", f.trigger_source);
  r.get("trigger_activation", f.trigger_activation);
  r.get("trigger_software", f.trigger_software);
  r.get("frame_rate", f.frame_rate);
  r.get("frame_rate_enable", f.frame_rate_enable);
  r.get("frame_start", f.frame_start);
  r.get("strobe_line", f.strobe_line);
  r.get("strobe_source", f.strobe_source);
  r.get("input_line", f.input_line);
  r.get("activation", f.activation);
  r.checkUnknown();
}

void readExposure(Reader r, ExposureConfig& e) {
  r.get("enabled", e.enabled);
  r.get("target_l", e.target_l);
  r.get("grid_rows", e.grid_rows);
  r.get("grid_cols", e.grid_cols);
  r.get("weights", e.weights);
  r.get("kp", e.kp);
  r.get("ki", e.ki);
  r.get("kd", e.kd);
  r.get("integral_limit", e.integral_limit);
  r.checkUnknown();
}

void readGrayCard(Reader r, GrayCardConfig& g) {
  r.get("enabled", g.enabled);
  r.get("x", g.x);
  r.get("y", g.y);
  r.get("width", g.width);
  r.get("height", g.height);
  r.get("rgb_reference", g.rgb_reference);
  r.get("nir_reference", g.nir_reference);
  r.checkUnknown();
}

}  // namespace

AcquisitionConfig loadAcquisitionConfig(const std::string& path) {
  const YAML::Node root = detail::loadYamlFile(path, "capture config");
  AcquisitionConfig c;
  Reader r(path, root, "");
  readCamera(r.section("rgb_camera"), c.rgb);
  readCamera(r.section("nir_camera"), c.nir);
  r.get("trigger", c.trigger);
  r.get("master", c.master);
  r.get("frame_rate", c.frame_rate, 0.01, 10000.0);
  r.get("software_trigger_frame_rate", c.software_trigger_frame_rate, 0.0, 10000.0);
  r.get("pair_tolerance_ms", c.pair_tolerance_ms, 0.0, 60000.0);
  r.get("timestamp", c.timestamp);
  // 0 ms would call every camera lost at once (exit 3) although nothing is wrong.
  r.get("frame_timeout_ms", c.frame_timeout_ms, 1.0, 3600000.0);
  r.get("on_camera_lost", c.on_camera_lost);
  r.get("reconnect_timeout_s", c.reconnect_timeout_s, 0.0, 86400.0);
  r.get("buffers", c.buffers, 1, 64);  // each buffer holds one frame of each camera
  r.get("image_format", c.image_format);
  readFeatures(r.section("features"), c.features);
  readExposure(r.section("exposure"), c.exposure);
  readGrayCard(r.section("gray_card"), c.gray_card);
  r.checkUnknown();
  if (c.gray_card.rgb_reference.size() != 3)
    throw InputError("capture config '" + path +
                     "': 'gray_card.rgb_reference' needs 3 values (B, G, R)");
  try {
    exposureWeights(c.exposure);
  } catch (const InputError& e) {
    throw InputError("capture config '" + path + "': " + e.what());
  }
  return c;
}

}  // namespace msstereo
