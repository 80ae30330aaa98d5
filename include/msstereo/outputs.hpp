// The files `msstereo process` writes, all with the RGB image as reference view:
// disparity.pfm, disparity.png, disparity16.png, ndvi.tiff, classes.png, overlay.png,
// cloud_classified.{pcd,ply}, cloud_rgb.{pcd,ply}, report.json.
#pragma once

#include <future>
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

/// writeOutputs on a background thread, so that writing one frame overlaps computing the next
/// (`process --pairs`). One frame is written at a time: submit() first waits for the frame
/// before, and rethrows its error. Destroying the writer waits for the frame in flight.
class OutputWriter {
 public:
  OutputWriter() = default;
  ~OutputWriter();
  OutputWriter(const OutputWriter&) = delete;
  OutputWriter& operator=(const OutputWriter&) = delete;

  /// Waits for the previous frame (rethrowing its error), then starts writing this one.
  void submit(std::string dir, PipelineResult result, StereoGeometry geometry, int max_disparity,
              std::string report_json);
  /// Waits until the frame in flight is written; rethrows its error.
  void wait();

 private:
  std::future<void> pending_;
};

}  // namespace msstereo
