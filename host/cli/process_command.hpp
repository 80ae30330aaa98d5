// `msstereo process` as a function, shared by the CLI and `demo`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "msstereo/calibration.hpp"
#include "msstereo/config.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/types.hpp"

namespace msstereo::cli {

struct ProcessRequest {
  std::string rgb_path, nir_path, out_dir;
  std::string calib_path;  ///< empty: inputs are rectified and `geometry` is used as given
  StereoGeometry geometry;
  Config config;
  std::string config_path;  ///< the --config file `config` was read from, named in its errors
  int repeat = 1;
  bool quiet = false;
  bool save_rectified = false;       ///< also write rectified_rgb.png and rectified_nir.png
  std::vector<std::string> outputs;  ///< --outputs: the files written (selectOutputs); empty = all
};

/// Largest --repeat: a benchmark of a thousand runs is plenty, a typo of 1e9 must not run forever.
constexpr int kMaxRepeat = 1000;

struct ProcessOutcome {
  PipelineResult result;            ///< of the last repeat
  std::vector<StageTiming> median;  ///< per stage, median over the repeats
  double median_total_ms = 0;
  double median_total_cpu_ms = 0;  ///< process CPU time of a frame (StageTiming::cpu_milliseconds)
  double first_total_ms = 0;       ///< of the first run (its smaller buffers allocated)
  std::vector<double> total_ms;    ///< every run's total, in order (warm-up, then steady state)
  double read_ms = 0;              ///< reading and checking the two input images
  double prepare_ms = 0;           ///< Pipeline::prepare before the first run (the large buffers)
  double write_ms = 0;             ///< writing the output files (after report.json is made)
  long first_page_faults = 0;      ///< minor page faults of the first run
  long median_page_faults = 0;     ///< minor page faults of a run, median over the repeats
  StereoGeometry geometry;         ///< the geometry used (rectified one with --calib)
  Config config;  ///< the parameters used (the request's, with the calibration's gray card)
};

/// A pair as the pipeline wants it: RGB with 3 channels, NIR with one, 8 or 16 bit.
struct InputPair {
  cv::Mat rgb, nir;
};

/// Reads and checks one pair (readable, both the same size); InputError naming the file
/// otherwise.
InputPair readInputPair(const std::string& rgb_path, const std::string& nir_path,
                        const ProcessRequest& request);

/// The Pipeline of a run: the one check of its config (the Pipeline constructor's). An error names
/// request.config_path too, when there is one.
Pipeline makePipeline(const ProcessRequest& request, const Config& config);

/// validateConfig with the same message (for --print-config, which makes no Pipeline).
void checkConfig(const ProcessRequest& request, const Config& config);

/// InputError when the exclusion zones of `config` (border, no-overlap band, gray card) or its
/// max disparity leave no pixel of an image of `size` to match; a warning (unless quiet) when
/// they leave a thin strip. Called after the config's check (the Pipeline constructor).
void checkMatchableArea(const Config& config, cv::Size size, bool quiet);

/// The rectifier for request.calib_path at this image size, or none for rectified inputs.
/// When `config` is given and leaves exclusion.gray_card_rows at 0, it takes the card rows the
/// calibration carries (the rig's gray card).
std::optional<Rectifier> makeRectifier(const ProcessRequest& request, cv::Size size,
                                       Config* config = nullptr);

/// Rectifies the pair in place when there is a rectifier; returns the geometry to use.
StereoGeometry rectifyPair(const ProcessRequest& request, const std::optional<Rectifier>& rect,
                           InputPair& pair);

/// report.json of one frame: inputs, geometry, parameters, timings, counts, peak RSS.
std::string buildReport(const ProcessRequest& request, const ProcessOutcome& outcome);

/// Peak resident memory of this process so far (getrusage ru_maxrss), in MiB.
double peakRssMb();

/// `process --pairs DIR`: every NNNNNN_rgb / NNNNNN_nir pair of DIR (png or tiff, as
/// `msstereo capture` writes them) through one Pipeline; each frame's outputs go to
/// ROOT/frames/NNNNNN/ (ROOT = request.out_dir, or DIR when it is empty) while the next frame
/// is computed, and ROOT/summary.json lists the frames. SIGINT stops after the frame being
/// computed; every frame folder written is complete. Returns the exit code (0, or 130 when
/// interrupted).
int runProcessPairs(const ProcessRequest& request, const std::string& pairs_dir);

/// Reads, checks, rectifies, runs and writes. Throws InputError for bad input before anything is
/// written. request.config is checked once, by the Pipeline constructor, after the calibration's
/// gray card is applied.
ProcessOutcome runProcess(const ProcessRequest& request);

/// Entry point of `msstereo process ARGS...`; returns the exit code.
int processCommand(const std::vector<std::string>& args);

}  // namespace msstereo::cli
