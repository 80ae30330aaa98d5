// The capture config YAML: keys land in AcquisitionConfig, mistakes name the file and key.
#include <gtest/gtest.h>

#include <fstream>

#include "msstereo/acquisition.hpp"
#include "msstereo/types.hpp"
#include "test_support.hpp"

namespace msstereo {
namespace {

class AcquireConfig : public test::TempDirTest {
 protected:
  std::string write(const std::string& text) {
    const std::string file = path("capture.yaml");
    std::ofstream(file) << text;
    return file;
  }
  std::string errorOf(const std::string& text) {
    try {
      loadAcquisitionConfig(write(text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(AcquireConfig, KeysAreRead) {
  const AcquisitionConfig c = loadAcquisitionConfig(
      write("rgb_camera: {id: IDS-1, pixel_format: BayerRG12, width: 1280, height: 1024}\n"
            "nir_camera: {id: IDS-2, exposure_us: 800}\n"
            "trigger: hardware\nmaster: nir\nframe_rate: 12.5\npair_tolerance_ms: 5\n"
            "on_camera_lost: wait\nimage_format: tiff\n"
            "features: {line_source: LineSourceVendor, strobe_line: Line2}\n"
            "exposure: {target_l: 45, grid_rows: 3, grid_cols: 3, weights: [1,1,1,1,2,1,1,3,1], "
            "kd: 0.01}\n"
            "gray_card: {enabled: true, y: 0.02, rgb_reference: [0.4, 0.45, 0.5], nir_reference: "
            "0.6}\n"));
  EXPECT_EQ(c.rgb.id, "IDS-1");
  EXPECT_EQ(c.rgb.pixel_format, "BayerRG12");
  EXPECT_EQ(c.rgb.width, 1280);
  EXPECT_DOUBLE_EQ(c.nir.exposure_us, 800);
  EXPECT_EQ(c.trigger, "hardware");
  EXPECT_EQ(c.master, "nir");
  EXPECT_DOUBLE_EQ(c.frame_rate, 12.5);
  EXPECT_DOUBLE_EQ(c.pair_tolerance_ms, 5);
  EXPECT_EQ(c.on_camera_lost, "wait");
  EXPECT_EQ(c.image_format, "tiff");
  EXPECT_EQ(c.features.line_source, "LineSourceVendor");
  EXPECT_EQ(c.features.strobe_line, "Line2");
  EXPECT_EQ(c.features.trigger_mode, "TriggerMode");  // untouched default
  EXPECT_EQ(c.exposure.grid_rows, 3);
  EXPECT_EQ(c.exposure.weights.size(), 9u);
  EXPECT_DOUBLE_EQ(c.exposure.kd, 0.01);
  EXPECT_TRUE(c.gray_card.enabled);
  EXPECT_DOUBLE_EQ(c.gray_card.rgb_reference[2], 0.5);
  EXPECT_DOUBLE_EQ(c.gray_card.nir_reference, 0.6);
}

TEST_F(AcquireConfig, MistakesNameTheKey) {
  EXPECT_NE(errorOf("trigger_mode: On\n").find("unknown key 'trigger_mode'"), std::string::npos);
  EXPECT_NE(errorOf("features: {trigger_sauce: X}\n").find("features.trigger_sauce"),
            std::string::npos);
  EXPECT_NE(errorOf("frame_rate: fast\n").find("'frame_rate'"), std::string::npos);
  EXPECT_NE(errorOf("rgb_camera: 3\n").find("'rgb_camera' must be a mapping"), std::string::npos);
  EXPECT_NE(errorOf("exposure: {weights: [1, 2]}\n").find("25 values"), std::string::npos);
  EXPECT_NE(errorOf("gray_card: {rgb_reference: [0.5]}\n").find("3 values"), std::string::npos);
  EXPECT_NE(errorOf("a: [\n").find("not valid YAML"), std::string::npos);
  EXPECT_THROW(loadAcquisitionConfig(path("missing.yaml")), InputError);
  EXPECT_EQ(loadAcquisitionConfig(write("")).trigger, "software");  // empty file: defaults
}

}  // namespace
}  // namespace msstereo
