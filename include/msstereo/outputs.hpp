// The files `msstereo process` writes, all with the RGB image as reference view:
// disparity.pfm, disparity.png, disparity16.png, ndvi.tiff, classes.png, overlay.png,
// cloud_classified.{pcd,ply}, cloud_rgb.{pcd,ply}, confidence.{pfm,png}, report.json and the
// traversability files (outputFileNames()), or a selection of them (selectOutputs).
#pragma once

#include <functional>
#include <future>
#include <string>
#include <utility>
#include <vector>

#include "msstereo/io.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

/// Names of every file writeOutputs creates, in the order written.
const std::vector<std::string>& outputFileNames();

/// Names of the outputs written only when asked for (process --save-rectified). An earlier run's
/// file of such a name is removed when a later run does not write it.
const std::vector<std::string>& optionalOutputFileNames();

/// The files of outputFileNames() that `list` names, in that order, report.json always among
/// them. `list` is comma-separated; an entry is a file name ("cloud_rgb.ply"), a name without
/// its extension standing for every file of that name ("disparity": disparity.pfm and
/// disparity.png; "cloud_rgb": its .pcd and .ply), a group ("clouds": the four clouds; "pcd",
/// "ply": the clouds of one format; "pictures": every .png), or "all". InputError naming
/// `what` (e.g. "--outputs") and the entry otherwise, with the names it accepts.
std::vector<std::string> selectOutputs(const std::string& list, const std::string& what);

/// An output beyond the standard ones: its file name (one of optionalOutputFileNames()) and the
/// function that writes it to a given path.
using ExtraOutput = FileWriter;

/// Writes all outputs (and `extra`) into `dir` (created if missing). Everything is written into a
/// hidden staging folder inside `dir` first and moved into place only when all files exist; a
/// failure at any point leaves `dir` exactly as it was (an earlier run's files included, and the
/// folder removed if this call created it), then the error propagates. Other files in `dir`
/// are never touched. result.traversability must be computed (addTraversability, with the run's
/// config); std::logic_error otherwise. `selected` (selectOutputs; empty = all) limits the
/// standard files written; the others, left in `dir` by an earlier run, are removed on success.
void writeOutputs(const std::string& dir, const PipelineResult& result,
                  const StereoGeometry& geometry, int max_disparity, const std::string& report_json,
                  const std::vector<ExtraOutput>& extra = {},
                  const std::vector<std::string>& selected = {});

/// writeOutputs on a background thread, so that writing one frame overlaps computing the next
/// (`process --pairs`). One frame is written at a time: submit() first waits for the frame
/// before, and rethrows its error. Destroying the writer waits for the frame in flight.
class OutputWriter {
 public:
  /// `selected`: the files of each frame, as for writeOutputs (empty = all).
  explicit OutputWriter(std::vector<std::string> selected = {}) : selected_(std::move(selected)) {}
  ~OutputWriter();
  OutputWriter(const OutputWriter&) = delete;
  OutputWriter& operator=(const OutputWriter&) = delete;

  /// Waits for the previous frame (rethrowing its error), then starts writing this one.
  void submit(std::string dir, PipelineResult result, StereoGeometry geometry, int max_disparity,
              std::string report_json);
  /// Waits until the frame in flight is written; rethrows its error.
  void wait();

 private:
  std::vector<std::string> selected_;
  std::future<void> pending_;
};

}  // namespace msstereo
