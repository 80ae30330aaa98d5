// The whole matcher of the paper (Algorithm 2 with the sky mask of Algorithm 1) on a rectified
// RGB/NIR pair. Stages run in the order of the paper; each is a function of matching.hpp,
// preprocess.hpp or vegetation.hpp, and each is timed.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

struct StageTiming {
  std::string stage;
  double milliseconds = 0;  ///< wall time
  /// CPU time of the whole process during the stage (user + system, all threads; getrusage):
  /// up to the thread count times the wall time. Less sensitive than the wall time to other
  /// programs on a shared machine; in `process --pairs` it includes the writer thread's work.
  double cpu_milliseconds = 0;
};

struct PipelineResult {
  cv::Mat rgb8;              ///< reference view, 8-bit BGR (for pictures and coloured clouds)
  cv::Mat sky;               ///< CV_8UC1, 255 = sky
  cv::Mat excluded;          ///< CV_8UC1, 255 = exclusion zone
  cv::Mat disparity;         ///< CV_32FC1 subpixel disparity, NaN = invalid
  cv::Mat disparity_stage1;  ///< CV_32FC1 after the first refinement (for inspection)
  cv::Mat ndvi;              ///< CV_32FC1, NaN = no value
  cv::Mat classes;           ///< CV_8UC1 PixelClass
  /// CV_32FC1 in [0, 1] per pixel, NaN where there is no disparity; higher = more likely within
  /// 1 px of the truth (DESIGN.md, "Confidence"). Empty when the matcher gives none.
  cv::Mat confidence;
  /// Ground, bird's-eye grid and obstacles; filled by `process` (runProcess), which knows the
  /// geometry; computed = false when the caller did not run the step.
  TraversabilityMap traversability;
  int superpixels = 0;
  /// The frame's colour model of the NIR band (second_cost.colour_model); samples = 0 when the
  /// step did not run.
  ColourToNirModel colour_model;
  std::vector<StageTiming> timings;  ///< one entry per stage, in order
};

/// The pipeline with its working memory: the cost volumes (hundreds of MB at 1280x1024) are kept
/// between frames, so only the first frame pays for allocating them. Not thread-safe: one
/// Pipeline per thread.
/// Process-wide, glibc's malloc only (elsewhere, and under AddressSanitizer, nothing): memory a
/// frame frees stays with the process for the next frame (mallopt: blocks up to 32 MB from the
/// heap, no trimming below 1 GB free), instead of going back to the kernel and being page-faulted
/// in again each frame (~9 % of a 1280x1024 frame on the development VM). Pipeline::prepare calls
/// it; a program that wants glibc's default policy can call mallopt itself afterwards.
void retainFreedMemory();

class Pipeline {
 public:
  /// Checks the config (validateConfig: InputError naming the key) and creates its backend. This
  /// is the one check of a `msstereo process` run: the CLI applies its options and the
  /// calibration's gray card to the Config and leaves the ranges to this constructor.
  explicit Pipeline(Config config);
  ~Pipeline();
  Pipeline(Pipeline&&) noexcept;
  Pipeline& operator=(Pipeline&&) noexcept;

  /// See runPipeline.
  PipelineResult run(const cv::Mat& rgb, const cv::Mat& nir, bool rgb_is_left);
  /// Optional, before the first frame of this size: allocates and touches the working memory that
  /// run() keeps between frames (the cost volume, the semi-global scratch, the descriptor images;
  /// ~230 MB at 1280x1024 x 101), so that the first frame does not pay for its page faults. A
  /// frame of another size reallocates in run() as without it. Also calls retainFreedMemory() (a
  /// process-wide allocator setting) and maps in the heap a frame's temporaries take (80 B per
  /// pixel, ~105 MB at 1280x1024, allocated and freed on the calling thread, which should be the
  /// one that calls run()). Throws InputError for an empty size.
  void prepare(cv::Size size);
  const Config& config() const { return config_; }
  /// The box filter and the semi-global aggregation overwrite the pre-match cost volume in place
  /// (one 8-bit volume, 132 MB at 1280x1024 x 101). true gives each step its own volume instead
  /// (264 MB more), for the test that the in-place storage changes no output; default false.
  void keepSeparateVolumes(bool keep);

 private:
  struct Workspace;
  Config config_;
  std::unique_ptr<Workspace> workspace_;
};

/// The traversability step on a pipeline result, for the callers that know the geometry (the
/// Pipeline does not): `process`, `process --pairs`, `capture --process`. Fills
/// result.traversability with `config` (the run's config.traversability) and appends its time to
/// result.timings as the stage "traversability".
void addTraversability(PipelineResult& result, const StereoGeometry& geometry,
                       const TraversabilityConfig& config);

/// Runs the pipeline once (a fresh Pipeline). Inputs are rectified; rgb is 8/16-bit with 3
/// channels, nir 8/16-bit with one channel (callers reduce 3-channel NIR files). Throws InputError
/// for unusable inputs (sizes differ, max disparity not below the width).
PipelineResult runPipeline(const cv::Mat& rgb, const cv::Mat& nir, const Config& config,
                           bool rgb_is_left);

}  // namespace msstereo
