// The files `msstereo process` writes, all with the RGB image as reference view:
// disparity.pfm, disparity.png, disparity16.png, ndvi.tiff, classes.png, overlay.png,
// cloud_classified.{pcd,ply}, cloud_rgb.{pcd,ply}, report.json.
#pragma once

#include <string>
#include <vector>

#include "msstereo/pipeline.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

/// Names of every file writeOutputs creates, in the order written.
const std::vector<std::string>& outputFileNames();

/// Writes all outputs into `dir` (created if missing). Each file is written under a temporary
/// name and renamed; if anything fails, the files of this call that were already renamed are
/// removed again (and the folder, if this call created it), then the error propagates.
void writeOutputs(const std::string& dir, const PipelineResult& result,
                  const StereoGeometry& geometry, int max_disparity,
                  const std::string& report_json);

}  // namespace msstereo
