// The RGB/NIR camera pair: trigger set-up (software, or the paper's hardware trigger where the
// master's strobe line triggers the slave) and paired frames.
#include <arv.h>

#include "acquire/aravis_camera.hpp"
#include "msstereo/acquisition.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

using detail::AravisCamera;

struct CameraPair::Impl {
  AcquisitionConfig config;
  std::vector<std::string>* notices;
  std::unique_ptr<AravisCamera> rgb, nir;
  FramePairer pairer;

  Impl(const AcquisitionConfig& c, std::vector<std::string>* n)
      : config(c),
        notices(n),
        pairer(c.pair_tolerance_ms, 2 * std::size_t(std::max(1, c.buffers))) {}

  AravisCamera& camera(bool is_rgb) { return is_rgb ? *rgb : *nir; }

  void open() {
    if (config.trigger != "software" && config.trigger != "hardware")
      throw InputError("trigger must be 'software' or 'hardware', not '" + config.trigger + "'");
    if (config.master != "rgb" && config.master != "nir")
      throw InputError("master must be 'rgb' or 'nir', not '" + config.master + "'");
    if (config.timestamp != "system" && config.timestamp != "device")
      throw InputError("timestamp must be 'system' or 'device', not '" + config.timestamp + "'");
    if (config.rgb.id.empty()) throw InputError("no RGB camera given (--rgb-camera ID)");
    if (config.nir.id.empty()) throw InputError("no NIR camera given (--nir-camera ID)");
    // Aravis's "Fake_1" is one shared device id; two opens would be one camera twice.
    if (config.rgb.id == config.nir.id && config.rgb.id.rfind("fake:", 0) != 0)
      throw InputError("--rgb-camera and --nir-camera are the same camera '" + config.rgb.id + "'");
    rgb.reset();
    nir.reset();
    rgb = std::make_unique<AravisCamera>(config.rgb.id, "RGB");
    nir = std::make_unique<AravisCamera>(config.nir.id, "NIR");
    rgb->applySettings(config.rgb);
    nir->applySettings(config.nir);
    configureTrigger();
    rgb->startStream(config.buffers);
    nir->startStream(config.buffers);
  }

  void requireFeature(AravisCamera& cam, const std::string& name, const std::string& value) {
    if (!cam.hasFeature(name))
      throw InputError(cam.role() + " camera '" + cam.id() + "' has no feature " + name +
                       " (needed for the " + config.trigger +
                       " trigger; set its name under 'features' in the capture config)");
    cam.setString(name, value);
  }

  void configureTrigger() {
    const TriggerFeatures& f = config.features;
    if (config.trigger == "software") {
      for (AravisCamera* cam : {rgb.get(), nir.get()}) {
        cam->setOptional(f.trigger_selector, f.frame_start, notices);
        requireFeature(*cam, f.trigger_mode, "On");
        requireFeature(*cam, f.trigger_source, "Software");
        if (config.software_trigger_frame_rate > 0) {
          cam->setOptional(f.frame_rate_enable, "true", notices);
          if (!f.frame_rate.empty() && cam->hasFeature(f.frame_rate))
            cam->setFloat(f.frame_rate, config.software_trigger_frame_rate);
          else if (notices)
            notices->push_back(cam->role() + " camera '" + cam->id() + "' has no feature " +
                               f.frame_rate + "; software_trigger_frame_rate not applied");
        }
      }
      return;
    }
    // Hardware: the master free-runs at the frame rate and drives its strobe line during
    // exposure; the slave starts a frame on the rising edge of that signal on its input line.
    AravisCamera& master = camera(config.master == "rgb");
    AravisCamera& slave = camera(config.master != "rgb");
    master.setOptional(f.trigger_selector, f.frame_start, notices);
    requireFeature(master, f.trigger_mode, "Off");
    master.setOptional(f.frame_rate_enable, "true", notices);
    if (f.frame_rate.empty() || !master.hasFeature(f.frame_rate)) {
      if (notices)
        notices->push_back(master.role() + " camera '" + master.id() + "' has no feature " +
                           f.frame_rate + "; it runs at its own rate");
    } else {
      master.setFloat(f.frame_rate, config.frame_rate);
    }
    master.setOptional(f.line_selector, f.strobe_line, notices);
    master.setOptional(f.line_mode, "Output", notices);
    master.setOptional(f.line_source, f.strobe_source, notices);
    slave.setOptional(f.line_selector, f.input_line, notices);
    slave.setOptional(f.line_mode, "Input", notices);
    slave.setOptional(f.trigger_selector, f.frame_start, notices);
    requireFeature(slave, f.trigger_mode, "On");
    requireFeature(slave, f.trigger_source, f.input_line);
    slave.setOptional(f.trigger_activation, f.activation, notices);
  }

  /// One frame of a camera, or nothing when its buffer was incomplete; CameraLostError when none
  /// came within the frame timeout. With the software trigger a trigger may get lost (sent while
  /// the camera was not ready): after 100 ms without a frame it is sent again, counted as a drop.
  std::optional<Frame> frameOf(bool is_rgb) {
    AravisCamera& cam = camera(is_rgb);
    auto& dropped = is_rgb ? pairer.stats().dropped_rgb : pairer.stats().dropped_nir;
    const bool software = config.trigger == "software";
    const double slice =
        software ? std::min(config.frame_timeout_ms, 100.0) : config.frame_timeout_ms;
    for (double waited = 0;; waited += slice) {
      const std::uint64_t before = dropped;
      auto frame = cam.pop(slice, dropped);
      if (frame) {
        frame->timestamp_ns =
            config.timestamp == "device" ? frame->device_timestamp_ns : frame->system_timestamp_ns;
        return frame;
      }
      if (dropped != before) return std::nullopt;
      if (waited + slice >= config.frame_timeout_ms)
        throw CameraLostError(cam.role() + " camera '" + cam.id() + "' sent no frame for " +
                              std::to_string(int(config.frame_timeout_ms)) + " ms" +
                              (cam.lost() ? " and lost its connection" : ""));
      if (software) {
        ++dropped;
        cam.trigger(config.features.trigger_software);
      }
    }
  }

  FramePair next() {
    while (true) {
      if (config.trigger == "software") {
        rgb->trigger(config.features.trigger_software);
        nir->trigger(config.features.trigger_software);
      }
      std::optional<FramePair> pair;
      for (const bool is_rgb : {true, false}) {
        auto frame = frameOf(is_rgb);
        if (frame) {
          auto p = pairer.push(is_rgb, std::move(*frame));
          if (p) pair = std::move(p);
        }
      }
      if (pair) return std::move(*pair);
    }
  }
};

CameraPair::CameraPair(const AcquisitionConfig& config, std::vector<std::string>* notices)
    : impl_(std::make_unique<Impl>(config, notices)) {
  impl_->open();
}

CameraPair::~CameraPair() = default;

FramePair CameraPair::next() {
  return impl_->next();
}

void CameraPair::setExposure(bool rgb, double exposure_us) {
  impl_->camera(rgb).setExposure(exposure_us);
}

std::pair<double, double> CameraPair::exposureRange(bool rgb) const {
  return impl_->camera(rgb).exposureRange();
}

double CameraPair::exposure(bool rgb) const {
  return impl_->camera(rgb).exposure();
}

std::string CameraPair::feature(bool rgb, const std::string& name) const {
  return impl_->camera(rgb).get(name);
}

void CameraPair::reopen() {
  impl_->open();
}

const AcquisitionStats& CameraPair::stats() const {
  return impl_->pairer.stats();
}

void CameraPair::finish() {
  impl_->pairer.finish();
}

}  // namespace msstereo
