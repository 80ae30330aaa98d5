// Help texts of the subcommands (kept in one place so the README can quote them verbatim).
#pragma once

#include <string>

namespace msstereo::cli {

inline std::string mainUsage() {
  return R"(msstereo - multispectral (RGB/NIR) stereo matching and vegetation classification

usage: msstereo <command> [options]

commands:
  demo       render a small scene with ground truth, process it, print the scores
  process    RGB/NIR pair -> disparity, NDVI classes, point clouds
  eval       score a disparity map against ground truth
  devices    list the OpenCL and Vulkan compute devices and their limits
  calibrate  target images of the stereo rig -> calibration folder for 'process --calib'
  synth      render a simulated RGB/NIR scene of the rig with ground truth
  capture    record synchronized RGB/NIR pairs from two cameras (Aravis; --fake: no hardware)
  cameras    list the cameras Aravis sees (USB3 Vision, GigE Vision)
  bag        capture or synth folder -> rosbag of Image + CameraInfo (built with ROS, ros/)
  version    print the version

'msstereo <command> --help' describes a command's options.
exit codes: 0 success, 2 bad input or usage (the message names the file or option), 1 internal error,
            3 capture stopped because a camera was lost (the pairs recorded before are complete)
)";
}

inline std::string processUsage() {
  return R"(usage: msstereo process --rgb RGB_IMAGE --nir NIR_IMAGE --out DIR
                        (--calib CALIB.yaml | --rectified --focal F --baseline B [--cx CX --cy CY])
                        [--rgb-side left|right] [--max-disparity N] [--config CONFIG.yaml]
                        [--repeat N] [--backend cpu|opencl|vulkan|auto] [--device D]
                        [--threads N] [--min-confidence C] [--outputs LIST]
                        [--save-rectified] [--quiet]
       msstereo process --pairs DIR [--out ROOT] (--calib ... | --rectified ...) [options above]
       msstereo process [--config CONFIG.yaml] --print-config

  --pairs DIR          every NNNNNN_rgb.png / NNNNNN_nir.png pair of DIR (or .tiff, as 'msstereo
                       capture' writes them) through one pipeline; outputs of each frame in
                       ROOT/frames/NNNNNN/ (ROOT = --out, default DIR), ROOT/summary.json lists
                       them; Ctrl-C stops after the current frame, finished frames stay complete
  --rgb FILE           RGB image (8 or 16 bit, 3 channels), the reference view
  --nir FILE           NIR image (8 or 16 bit; a 3-channel file is reduced to gray with a notice)
  --out DIR            output folder (created if missing); all files appear at once, and a
                       failed run leaves an earlier run's files there exactly as they were
  --calib PATH         OpenCV stereo YAML (M1 D1 M2 D2 R T, image size), or a folder written by
                       'msstereo calibrate' (stereo.yaml or the ROS left.yaml/right.yaml pair);
                       the pair is rectified first
  --rectified          inputs are already rectified; needs --focal and --baseline
  --focal F            focal length in pixels (with --rectified; 0.05 .. 100 x the image side)
  --baseline B         baseline in metres (with --rectified; 0.001 .. 100)
  --cx CX, --cy CY     principal point in pixels, inside the image (default: image centre)
  --rgb-side SIDE      which camera the RGB one is: left (default) or right
  --max-disparity N    largest disparity searched, 1..width-1 (default 100, the paper's)
  --config FILE        YAML file with pipeline parameters (see --print-config)
  --repeat N           run the pipeline N times (1 .. 1000); timings are medians (default 1)
  --backend NAME       compute backend for edges, descriptors and pre-matching: cpu (default),
                       opencl, vulkan, or auto (an OpenCL GPU, else a Vulkan GPU, else cpu)
  --device D           device of the backend: index or part of the name (see 'msstereo devices';
                       default: the first)
  --threads N          worker threads for CPU stages, 0 .. 1024 (default 0 = all cores)
  --min-confidence C   drop disparities (and their points) whose confidence is below C, 0..1
                       (config key pixel.min_confidence; default 0 = keep all)
  --outputs LIST       the files to write, comma-separated (default all; report.json always):
                       file names (cloud_rgb.ply), names without extension for all of that name
                       (disparity = disparity.pfm + disparity.png), clouds, pcd, ply, pictures
                       (every .png), all; files of an earlier run left out are removed
  --save-rectified     also write rectified_rgb.png and rectified_nir.png (the views matched)
  --quiet              print nothing but errors (no warnings, no PCL messages)
  --print-config       print the parameters (defaults, or as loaded) as YAML, each number with
                       its allowed range, and exit
)";
}

inline std::string calibrateUsage() {
  return R"(usage: msstereo calibrate (--pattern acircles|chessboard --rows R --cols C --spacing S
                           | --target KIND:COLSxROWS:S [--target ...])
                          --left 'GLOB' --right 'GLOB' --out CALIB_DIR
                          [--rgb-side left|right] [--model auto|fisheye|pinhole|rational]
                          [--reference-intrinsics FILE --reference-extrinsics FILE] [--quiet]

Detects the target in every left/right pair (RGB or single-channel NIR, with CLAHE and inversion
tried when the plain image fails), calibrates each camera, then the pair, and writes CALIB_DIR/:
stereo.yaml (OpenCV stereo YAML, T in metres), left.yaml + right.yaml (ROS camera_info),
report.json, report.md and rectified_pair.png. 'msstereo process --calib CALIB_DIR' reads it.
  --pattern KIND       acircles (asymmetric circle grid) or chessboard
  --rows R             rows of circles (acircles) or of inner corners (chessboard)
  --cols C             circles per row (acircles) or inner corners per row (chessboard)
  --spacing S          metres; chessboard: square side; acircles: distance between neighbouring
                       rows (circles in one row are 2 S apart, as in OpenCV's samples)
  --target SPEC        KIND:COLSxROWS:S, e.g. acircles:4x11:0.02; repeat for targets of several
                       scales (each needs its own grid size); per pair the first found is used
  --left GLOB          left camera images (quote it); sorted in natural order
  --right GLOB         right camera images; the i-th right image pairs with the i-th left one
  --out DIR            calibration folder (created if missing); nothing is written on error
  --rgb-side SIDE      which camera is the RGB one: left (default) or right
  --model NAME         auto (default: of the models whose rectified views are mostly valid, the
                       one with the lowest epipolar error on held-out pairs), fisheye
                       (equidistant, 4 coefficients), pinhole (5) or rational (8)
  --reference-intrinsics FILE, --reference-extrinsics FILE
                       an existing OpenCV calibration (stereo_calib layout) to compare against
  --quiet              print nothing but errors
)";
}

inline std::string demoUsage() {
  return R"(usage: msstereo demo [--out DIR] [--scene NAME] [--seed S] [--threads N]

Renders a built-in scene (default post-hedge: a post in front of a hedge, grass tufts, sky; no
gray card) at 640x512 (f = 550 px, 48 mm baseline), writes it with its ground truth to
DIR/input/ (as 'msstereo synth' does), runs 'process' on it into DIR/output/ and prints
disparity, thin-object and classification scores.
  --out DIR     folder for inputs and outputs (default: msstereo-demo)
  --scene NAME  built-in scene (see 'msstereo synth --list'; default post-hedge)
  --seed S      scene seed (default 1)
  --threads N   worker threads (default 0 = all cores)
)";
}

inline std::string synthUsage() {
  return R"(usage: msstereo synth --scene NAME|SCENE.yaml --out DIR [--seed S] [--width W --height H]
       msstereo synth --list

Renders a simulated scene seen by the RGB/NIR rig (default 1280x1024, f = 1100 px, baseline
48 mm) by ray casting, with exact ground truth, into DIR/: rgb.png (left, 8-bit BGR), nir.png
(right, 8 or 16 bit), gt.pfm (left-view disparity, inf = unknown), nonocc.png (255 = visible in
both views, 0 = hidden from the right camera), gt_classes.png (0 unknown, 1 vegetation, 2 non-vegetation, 3 sky),
object_ids.png (16 bit: 0 sky, 1 gray card, 2 ground, 3.. objects then grass patches),
materials.png, thin_mask.png (255 = thin object), calib.yaml (for 'process --calib') and
scene.yaml (the scene; '--scene DIR/scene.yaml' renders it again byte for byte). All files
appear at once or none; files of an earlier scene in DIR are replaced, never mixed with them.
  --scene S     a built-in scene name, or a scene file (YAML, the format of scene.yaml)
  --out DIR     output folder (created if missing)
  --seed S      seed of grass placement, textures and sensor noise (default: the scene's, 1)
  --width W     image width; the focal length scales with it (one of W, H keeps the aspect)
  --height H    image height
  --list        print the built-in scenes and exit
)";
}

inline std::string evalUsage() {
  return R"(usage: msstereo eval --disparity D --gt GT [--gt-scale S] [--gt-negate] [--gt-zero-unknown]
                     [--mask M.png]
                     [--nonocc NONOCC.png | --occluded OCC.png | --gt-right GT_RIGHT
                      [--lr-tolerance T]]
                     [--thin-mask M.png] [--confidence C.pfm] [--max-error-image OUT.png] [--json]
       msstereo eval --disparity D --points FILE [--points-reference first|second]
                     [--rgb-side left|right] [--json]
       msstereo eval --classes PRED.png --labels GT.png [--json]
       msstereo eval --scene SCENE_DIR --traversability OUT_DIR [--json]

Dense mode (--gt): bad-0.5/1/2/4 in percent of known ground-truth pixels (a missing estimate
counts as bad), mean and RMS error over estimated pixels, density; over all known pixels and,
with --nonocc, --occluded or --gt-right, over the non-occluded ones. The modes can be combined.
Scores over no pixel (no known ground truth, an empty mask, all points outside) are an error.
  --disparity FILE       estimate: .pfm (inf = none), float32 .tif/.tiff (NaN/inf = none), or
                         16-bit PNG (KITTI, value/256; 0 = none)
  --disparity-scale S    divisor for an integer (PNG/PGM) estimate (default 256 for 16-bit, 1 for 8-bit)
  --disparity-negate     the estimate file stores -d
  --gt FILE              ground truth, same formats (.pfm, float .tif, PNG/PGM; 0 = unknown)
  --gt-scale S           divisor for PNG/PGM ground truth (default 256 for 16-bit = KITTI, 1 for
                         8-bit; Middlebury: tsukuba 16, venus 8, teddy/cones 4)
  --gt-negate            the ground truth stores -d (the CNES Pandora convention); a map whose
                         known values are all negative is refused with this hint
  --gt-zero-unknown      0 in a float ground truth (.pfm/.tif) means unknown, as in the
                         Middlebury-derived middlebury/cones-lr disp_*.tif (integer files: always)
  --mask FILE            only pixels where this 8-bit image is non-zero count
  --nonocc FILE          8-bit mask, 255 = visible in both views (Middlebury nonocc.png, synth's
                         nonocc.png); --occlusion FILE is the older name of the same option
  --occluded FILE        8-bit mask of the opposite meaning, 255 = occluded
  --gt-right FILE        right-view ground truth (same format and scale as --gt): non-occluded =
                         left pixel (x, y) whose right truth at x - d agrees within --lr-tolerance
  --lr-tolerance T       pixels (default 1)
  --thin-mask FILE       8-bit mask of thin objects: thin-object score = percent of its known
                         pixels whose estimate is within 2 px (missing = miss)
  --confidence FILE      confidence map (confidence.pfm of 'process'): sparsification curve, the
                         bad-2 of the most confident 10, 20, ..., 100 % (non-occluded with
                         --occlusion/--gt-right); it should rise with the share
  --max-error-image OUT  colour error map PNG: dark green <= 0.5 px, green <= 1, yellow <= 2,
                         orange <= 4, red > 4, magenta no estimate, black unknown/masked
Sparse mode (--points): one 'x1 y1 x2 y2' line per correspondence (# comments allowed).
  --points-reference W   which pair is in the reference view of D: first (default) or second.
                         DASC groundtruth.txt lists NIR img1 -> RGB img2: with msstereo's RGB
                         reference use 'second'
  --rgb-side SIDE        reference camera side: left (default): gt d = x_ref - x_other; right:
                         x_other - x_ref. The estimate is read at the reference point rounded to
                         the nearest pixel; points outside the image are counted, not scored
Classification mode: IoU, precision, recall of vegetation, non-vegetation and sky over the
labelled pixels (an unknown prediction is a miss), accuracy, share classified.
  --classes FILE         prediction: classes.png of 'msstereo process' (colours, legend strip cut
                         off), or an 8-bit image of PixelClass values (0 unknown, 1 vegetation,
                         2 non-vegetation, 3 sky)
  --labels FILE          labels: PixelClass values (0 = unlabelled, not scored), a 0/255 vegetation
                         mask (255 vegetation, 0 non-vegetation), or an image in the classes.png
                         colours without the legend strip
Traversability mode: a 'process' output folder against the 'synth' scene folder it came from.
  --scene DIR            scene folder (its scene.yaml holds every object's footprint)
  --traversability DIR   output folder (traversability.yaml, traversability_classes.png,
                         obstacles.json). Per solid object: detected (an obstacle centre within
                         15 cm of its footprint) and position error; false obstacle share = solid
                         cells among the known cells in grass patches > 20 cm from any solid
                         object; free-space accuracy = known truly free/grass cells in view
                         marked free or grass
  --json                 print JSON instead of tables (top-level keys = all-pixel scores; sections
                         all, nonocc, thin, points, classes, traversability)
)";
}

inline std::string devicesUsage() {
  return R"(usage: msstereo devices [--json]

Lists the compute devices the opencl and vulkan backends can use, with their index (for
'process --device N'), type and limits: max work-group size, global and local memory, largest
buffer (OpenCL max allocation, Vulkan maxStorageBufferRange). An API without a driver is named
with the reason. The cpu backend needs no device.
  --json       print JSON instead of text
)";
}

inline std::string captureUsage() {
  return R"(usage: msstereo capture (--rgb-camera ID --nir-camera ID | --fake) --out DIR [--frames N]
                        [--config CAPTURE.yaml] [--trigger software|hardware]
                        [--on-camera-lost stop|wait] [--format png|tiff]
                        [--process (--calib CALIB | --focal F --baseline B)
                         [--pipeline-config CONFIG.yaml] [--max-disparity N] [--rgb-side left|right]
                         [--outputs LIST]]
                        [--overwrite] [--quiet]

Records synchronized pairs (frames paired by timestamp; dropped and unpaired frames are counted,
never mixed) with the exposure loop and gray-card gains, into DIR/pairs/: NNNNNN_rgb.png,
NNNNNN_nir.png (lossless, 16 bit where the camera gives more than 8) and NNNNNN.json (timestamps,
exposure, gain, gray-card gains); every file is written under a temporary name and renamed, the
.json last. DIR/capture.json: counters and why the capture ended. Ctrl-C ends it cleanly.
  --rgb-camera ID      RGB camera (an id from 'msstereo cameras', or fake:NAME)
  --nir-camera ID      NIR camera
  --fake               two in-process Aravis fake cameras (fake:RGB BayerRG8, fake:NIR Mono8,
                       320x240 unless the config sets a size); no hardware needed
  --out DIR            output folder (created if missing); must be empty, see --overwrite
  --overwrite          remove an earlier capture in DIR (pairs/, frames/, capture.json) first
  --frames N           stop after N pairs (default 0 = until Ctrl-C or a camera is lost)
  --config FILE        capture config YAML: cameras, trigger and feature names, pairing,
                       exposure, gray card (README "Acquisition")
  --trigger MODE       software (default): the host triggers both cameras; hardware: the master
                       free-runs and its strobe line triggers the other camera
  --on-camera-lost P   stop (default): end the capture; wait: reopen until reconnect_timeout_s
  --format EXT         png (default) or tiff
  --process            also run the pipeline on each pair into DIR/frames/NNNNNN/ ('process'
                       outputs); needs --calib, or --focal and --baseline for rectified cameras
  --calib PATH         rectification as for 'process --calib' (OpenCV stereo YAML, or a folder
                       with stereo.yaml or the ROS left.yaml/right.yaml pair)
  --focal F            focal length in pixels (rectified cameras, without --calib)
  --baseline B         baseline in metres (rectified cameras, without --calib)
  --pipeline-config F  pipeline parameters for --process (as 'process --config')
  --max-disparity N    largest disparity searched with --process
  --outputs LIST       the files of each processed frame, as 'process --outputs' (default all)
  --rgb-side SIDE      which camera the RGB one is: left (default) or right
  --quiet              print nothing but errors
exit codes: 0 done (frames recorded or Ctrl-C), 2 bad input (a missing camera: the message lists
the cameras found), 3 a camera was lost during the capture (pairs recorded before are complete)
)";
}

inline std::string camerasUsage() {
  return R"(usage: msstereo cameras [--fake] [--json]

Lists the cameras Aravis sees on its USB3 Vision and GigE Vision interfaces: the id to pass to
'capture --rgb-camera/--nir-camera', vendor, model, serial, protocol and address.
  --fake       include Aravis's in-process fake interface
  --json       print JSON instead of text
)";
}

}  // namespace msstereo::cli
