// `msstereo process` as a function, shared by the CLI and `demo`.
#pragma once

#include <string>
#include <vector>

#include "msstereo/config.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/types.hpp"

namespace msstereo::cli {

struct ProcessRequest {
  std::string rgb_path, nir_path, out_dir;
  std::string calib_path;  ///< empty: inputs are rectified and `geometry` is used as given
  StereoGeometry geometry;
  Config config;
  int repeat = 1;
  bool quiet = false;
  bool save_rectified = false;  ///< also write rectified_rgb.png and rectified_nir.png
};

/// Largest --repeat: a benchmark of a thousand runs is plenty, a typo of 1e9 must not run forever.
constexpr int kMaxRepeat = 1000;

struct ProcessOutcome {
  PipelineResult result;            ///< of the last repeat
  std::vector<StageTiming> median;  ///< per stage, median over the repeats
  double median_total_ms = 0;
  StereoGeometry geometry;  ///< the geometry used (rectified one with --calib)
  Config config;  ///< the parameters used (the request's, with the calibration's gray card)
};

/// Reads, checks, rectifies, runs and writes. Throws InputError for bad input before anything is
/// written.
ProcessOutcome runProcess(const ProcessRequest& request);

/// Entry point of `msstereo process ARGS...`; returns the exit code.
int processCommand(const std::vector<std::string>& args);

}  // namespace msstereo::cli
