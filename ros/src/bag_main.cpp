// msstereo_bag (`msstereo bag`): a rosbag of the pairs of a capture or synth folder, as raw
// sensor_msgs/Image + CameraInfo on rgb/ and nir/, so a recording can be replayed into the node.
#include <ros/time.h>
#include <rosbag/bag.h>
#include <sensor_msgs/image_encodings.h>

#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/arguments.hpp"
#include "msstereo/calibration.hpp"
#include "msstereo/io.hpp"
#include "msstereo_ros/messages.hpp"
#include "msstereo_ros/pairs_folder.hpp"

namespace {

namespace enc = sensor_msgs::image_encodings;
using msstereo::InputError;

const char* kUsage =
    "usage: msstereo bag --pairs DIR --out FILE.bag [--calib PATH] [--rgb-side left|right]\n"
    "                    [--rate HZ] [--start S] [--rgb-frame ID] [--nir-frame ID]\n"
    "\n"
    "Writes the pairs of DIR as a rosbag: rgb/image_raw, rgb/camera_info, nir/image_raw,\n"
    "nir/camera_info (the topics msstereo_node subscribes to).\n"
    "  --pairs DIR       a folder of 'msstereo capture' (pairs/NNNNNN.json, their timestamps), of\n"
    "                    'msstereo synth' (rgb.png, nir.png, calib.yaml), or of synth folders\n"
    "  --out FILE        the bag (written under a temporary name, renamed when complete)\n"
    "  --calib PATH      calibration for the camera_infos (as process --calib); default: synth's\n"
    "                    calib.yaml\n"
    "  --rgb-side SIDE   which camera the RGB one is: left (default) or right\n"
    "  --rate HZ         frame rate of the stamps of pairs without timestamps (default 10)\n"
    "  --start S         stamp of the first such pair, seconds (default 1000000000)\n"
    "  --rgb-frame ID    frame_id of the RGB images (default msstereo_rgb_optical_frame)\n"
    "  --nir-frame ID    frame_id of the NIR images (default msstereo_nir_optical_frame)\n";

cv::Mat readInput(const std::string& path, bool colour) {
  cv::Mat img = msstereo::readImageChecked(path, colour ? "RGB image" : "NIR image");
  if (img.depth() != CV_8U && img.depth() != CV_16U)
    throw InputError("image '" + path + "': only 8- and 16-bit images are supported");
  if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  if (colour && img.channels() != 3)
    throw InputError("RGB image '" + path + "': needs 3 colour channels, has " +
                     std::to_string(img.channels()));
  if (!colour && img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2GRAY);
  return img;
}

std::string encodingOf(const cv::Mat& img) {
  if (img.channels() == 3) return img.depth() == CV_16U ? enc::BGR16 : enc::BGR8;
  return img.depth() == CV_16U ? enc::MONO16 : enc::MONO8;
}

int run(const std::vector<std::string>& args) {
  msstereo::cli::Arguments a("bag", args,
                             {"--pairs", "--out", "--calib", "--rgb-side", "--rate", "--start",
                              "--rgb-frame", "--nir-frame"},
                             {});
  const std::string dir = a.require("--pairs"), out = a.require("--out");
  const std::string side = a.get("--rgb-side", "left");
  if (side != "left" && side != "right")
    throw InputError("bag: --rgb-side must be 'left' or 'right', got '" + side + "'");
  const bool rgb_left = side == "left";
  const double rate = a.getDouble("--rate", 10), start = a.getDouble("--start", 1e9);
  if (!(rate > 0)) throw InputError("bag: --rate must be > 0");
  if (!(start > 0)) throw InputError("bag: --start must be > 0 (stamp 0 means 'unset' in ROS)");
  const std::string rgb_frame = a.get("--rgb-frame", "msstereo_rgb_optical_frame");
  const std::string nir_frame = a.get("--nir-frame", "msstereo_nir_optical_frame");
  const std::vector<msstereo_ros::RecordedPair> pairs = msstereo_ros::readPairsFolder(dir);

  // Everything is read and checked before the bag is opened, so bad input leaves no file.
  struct Frame {
    cv::Mat rgb, nir;
    sensor_msgs::CameraInfo rgb_info, nir_info;
    double rgb_stamp, nir_stamp;
  };
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& p = pairs[i];
    Frame f;
    f.rgb = readInput(p.rgb_path, true);
    f.nir = readInput(p.nir_path, false);
    if (f.rgb.size() != f.nir.size())
      throw InputError("pair '" + p.rgb_path + "', '" + p.nir_path +
                       "': the images differ in size");
    const std::string calib_path = a.get("--calib", p.calib_path);
    if (calib_path.empty())
      throw InputError("bag: pair '" + p.rgb_path +
                       "' has no calibration beside it; give --calib (the camera_infos need it)");
    const msstereo::StereoCalibration calib =
        msstereo::loadCalibrationPath(calib_path, f.rgb.size());
    if (calib.image_size != f.rgb.size())
      throw InputError("calibration '" + calib_path + "' is for " +
                       std::to_string(calib.image_size.width) + "x" +
                       std::to_string(calib.image_size.height) + " images, pair '" + p.rgb_path +
                       "' is " + std::to_string(f.rgb.cols) + "x" + std::to_string(f.rgb.rows));
    const msstereo::Rectifier rect = msstereo::Rectifier::create(calib, rgb_left);
    sensor_msgs::CameraInfo left, right;
    msstereo_ros::rawCameraInfos(calib, rect, left, right);
    f.rgb_info = rgb_left ? left : right;
    f.nir_info = rgb_left ? right : left;
    const double synthetic = start + static_cast<double>(i) / rate;
    f.rgb_stamp = p.rgb_stamp_s > 0 ? p.rgb_stamp_s : synthetic;
    f.nir_stamp = p.nir_stamp_s > 0 ? p.nir_stamp_s : synthetic;
    frames.push_back(std::move(f));
  }

  const std::string tmp = msstereo::temporaryPathFor(out);
  try {
    rosbag::Bag bag(tmp, rosbag::bagmode::Write);
    std::uint32_t seq = 0;
    for (Frame& f : frames) {
      std_msgs::Header rh, nh;
      rh.seq = nh.seq = seq++;
      rh.stamp = ros::Time(f.rgb_stamp);
      nh.stamp = ros::Time(f.nir_stamp);
      rh.frame_id = rgb_frame;
      nh.frame_id = nir_frame;
      f.rgb_info.header = rh;
      f.nir_info.header = nh;
      // Message time = header stamp, so `rosbag play` replays the recorded timing.
      bag.write("/rgb/camera_info", rh.stamp, f.rgb_info);
      bag.write("/rgb/image_raw", rh.stamp,
                *msstereo_ros::imageMessage(f.rgb, encodingOf(f.rgb), rh));
      bag.write("/nir/camera_info", nh.stamp, f.nir_info);
      bag.write("/nir/image_raw", nh.stamp,
                *msstereo_ros::imageMessage(f.nir, encodingOf(f.nir), nh));
    }
    bag.close();
    msstereo::commitFile(tmp, out);
  } catch (const rosbag::BagException& e) {
    std::remove(tmp.c_str());
    throw InputError("bag '" + out + "' cannot be written: " + e.what());
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::cerr << "msstereo bag: " << frames.size() << " pairs written to " << out << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  for (const auto& s : args) {
    if (s == "--help" || s == "-h") {
      std::cout << kUsage;
      return 0;
    }
  }
  try {
    return run(args);
  } catch (const InputError& e) {
    std::cerr << "msstereo bag: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "msstereo bag: internal error: " << e.what() << "\n";
    return 1;
  }
}
