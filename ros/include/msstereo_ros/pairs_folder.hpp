// The recorded pairs of a folder written by `msstereo capture` (pairs/NNNNNN.json with the
// images and their timestamps) or `msstereo synth` (rgb.png, nir.png, calib.yaml; a folder of
// such folders is a sequence), for `msstereo bag`. ROS-free.
#pragma once

#include <string>
#include <vector>

namespace msstereo_ros {

struct RecordedPair {
  std::string rgb_path, nir_path;
  double rgb_stamp_s = 0, nir_stamp_s = 0;  ///< capture timestamps; 0 = none recorded
  std::string calib_path;                   ///< synth's calib.yaml beside the images, if any
};

/// The pairs of `dir` in recording order. Throws msstereo::InputError naming the folder or file
/// when it is neither layout or a pair's metadata is unreadable.
std::vector<RecordedPair> readPairsFolder(const std::string& dir);

}  // namespace msstereo_ros
