// Writes a rendered scene and its ground truth into a folder, all files at once or none.
#include <filesystem>
#include <string>

#include "msstereo/io.hpp"
#include "msstereo/scene.hpp"

namespace msstereo {

std::string calibrationYaml(const RenderedScene& scene, int gray_card_rows) {
  const StereoCalibration& c = scene.calibration;
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment("msstereo synth: ideal rig calibration (camera 1 = left = RGB, 2 = right = NIR)");
  fs << "M1" << c.M1 << "D1" << c.D1 << "M2" << c.M2 << "D2" << c.D2 << "R" << c.R << "T" << c.T;
  fs << "T_units"
     << "m";
  fs << "distortion_model"
     << "pinhole";
  fs << "width" << c.image_size.width << "height" << c.image_size.height;
  if (gray_card_rows > 0) {
    fs.writeComment(
        "rows at the top covered by the rig's gray card (process --calib excludes them)");
    fs << "gray_card_rows" << gray_card_rows;
  }
  return fs.releaseAndGetString();
}

const std::vector<std::string>& sceneFileNames() {
  static const std::vector<std::string> names = {
      "rgb.png",        "nir.png",       "gt.pfm",        "nonocc.png", "gt_classes.png",
      "object_ids.png", "materials.png", "thin_mask.png", "calib.yaml", "scene.yaml"};
  return names;
}

void writeSceneFiles(const std::string& dir, const SceneSpec& spec, const RenderedScene& scene) {
  // nonocc.png: 255 = visible in both views, Middlebury's meaning and the name says so
  // (DESIGN.md, "Masks"); the renderer's occlusion mask is its complement.
  const cv::Mat nonocc = scene.occlusion == 0;
  const auto image = [](const cv::Mat& m) {
    return [&m](const std::string& p) { writeImageAtomic(p, m); };
  };
  const std::string calib = calibrationYaml(scene, spec.rig.gray_card_rows),
                    spec_yaml = sceneSpecYaml(spec);
  const std::vector<std::string>& n = sceneFileNames();
  // All files or none, and nothing of an earlier scene in the same folder stays beside them
  // (occlusion.png is the name older versions wrote, with the opposite meaning).
  writeFileSet(dir,
               {{n[0], image(scene.rgb)},
                {n[1], image(scene.nir)},
                {n[2], [&](const std::string& p) { writePfm(p, scene.gt_disparity); }},
                {n[3], image(nonocc)},
                {n[4], image(scene.classes)},
                {n[5], image(scene.object_ids)},
                {n[6], image(scene.materials)},
                {n[7], image(scene.thin_mask)},
                {n[8], [&](const std::string& p) { writeTextAtomic(p, calib); }},
                {n[9], [&](const std::string& p) { writeTextAtomic(p, spec_yaml); }}},
               {"occlusion.png"});
}

}  // namespace msstereo
