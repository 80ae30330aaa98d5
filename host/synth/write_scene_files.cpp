// Writes a rendered scene and its ground truth into a folder, every file atomically.
#include <filesystem>
#include <string>

#include "msstereo/io.hpp"
#include "msstereo/scene.hpp"

namespace msstereo {

std::string calibrationYaml(const RenderedScene& scene) {
  const StereoCalibration& c = scene.calibration;
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment("msstereo synth: ideal rig calibration (camera 1 = left = RGB, 2 = right = NIR)");
  fs << "M1" << c.M1 << "D1" << c.D1 << "M2" << c.M2 << "D2" << c.D2 << "R" << c.R << "T" << c.T;
  fs << "T_units"
     << "m";
  fs << "distortion_model"
     << "pinhole";
  fs << "width" << c.image_size.width << "height" << c.image_size.height;
  return fs.releaseAndGetString();
}

void writeSceneFiles(const std::string& dir, const SceneSpec& spec, const RenderedScene& scene) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("cannot create output folder '" + dir + "' (" + ec.message() + ")");
  const std::filesystem::path d(dir);
  writeImageAtomic((d / "rgb.png").string(), scene.rgb);
  writeImageAtomic((d / "nir.png").string(), scene.nir);
  writePfm((d / "gt.pfm").string(), scene.gt_disparity);
  writeImageAtomic((d / "occlusion.png").string(), scene.occlusion);
  writeImageAtomic((d / "gt_classes.png").string(), scene.classes);
  writeImageAtomic((d / "object_ids.png").string(), scene.object_ids);
  writeImageAtomic((d / "materials.png").string(), scene.materials);
  writeImageAtomic((d / "thin_mask.png").string(), scene.thin_mask);
  writeTextAtomic((d / "calib.yaml").string(), calibrationYaml(scene));
  writeTextAtomic((d / "scene.yaml").string(), sceneSpecYaml(spec));
}

}  // namespace msstereo
