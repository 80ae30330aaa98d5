// Conversions between msstereo's results and ROS 1 messages. The core library stays free of ROS;
// everything ROS-specific lives in ros/.
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <stereo_msgs/DisparityImage.h>

#include <opencv2/core.hpp>
#include <string>

#include "msstereo/calibration.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/types.hpp"

namespace msstereo_ros {

/// The stereo calibration described by the raw cameras' camera_infos (K, D, R, P as the ROS
/// camera_calibration tool writes them); `left` is the camera whose P has no baseline term.
/// Checks and extrinsics are msstereo::calibrationFromCameraInfoPair's, as for ROS YAML files.
/// Throws msstereo::InputError naming `left_name` / `right_name` (the topics) and the field.
msstereo::StereoCalibration calibrationFromCameraInfos(const sensor_msgs::CameraInfo& left,
                                                       const sensor_msgs::CameraInfo& right,
                                                       const std::string& left_name,
                                                       const std::string& right_name);

/// The raw cameras' camera_infos of a calibration (K, D, and R, P of the rectification), the
/// inverse of calibrationFromCameraInfos. Throws InputError for distortion models ROS cannot
/// carry (12 or 14 coefficients).
void rawCameraInfos(const msstereo::StereoCalibration& calib, const msstereo::Rectifier& rect,
                    sensor_msgs::CameraInfo& left, sensor_msgs::CameraInfo& right);

/// Camera_infos of the rectified pair: no distortion, R = I, both with the same K (fx = fy =
/// focal, cx, cy), so image_geometry::StereoCameraModel accepts them; the right camera's P has
/// Tx = -focal * baseline. Headers are left for the caller.
void rectifiedCameraInfos(const msstereo::StereoGeometry& geometry, cv::Size size,
                          sensor_msgs::CameraInfo& left, sensor_msgs::CameraInfo& right);

/// stereo_msgs/DisparityImage as stereo_image_proc fills it: 32FC1 (NaN = no estimate, the msstereo
/// convention), f, T, min_disparity 0, max_disparity, delta_d, and as valid window the bounding box
/// of the pixels outside the exclusion zones (where the matcher can give a disparity at all).
stereo_msgs::DisparityImagePtr disparityMessage(const msstereo::PipelineResult& result,
                                                const msstereo::StereoGeometry& geometry,
                                                int max_disparity, double delta_d,
                                                const std_msgs::Header& header);

/// Organized cloud (height x width of the image, is_dense false): fields x y z (metres, optical
/// frame), rgb (PCL packed float), ndvi, class (uint8 PixelClass), confidence (NaN when the
/// pipeline gives none). x y z are NaN where there is no point (no disparity, d <= 0, sky), and
/// are computed exactly as msstereo's PCD clouds (makeRgbCloud), so both agree bit for bit.
sensor_msgs::PointCloud2Ptr cloudMessage(const msstereo::PipelineResult& result,
                                         const msstereo::StereoGeometry& geometry,
                                         const std_msgs::Header& header);

/// REP 118 depth image: 32FC1 metres along the optical axis, NaN = no estimate.
sensor_msgs::ImagePtr depthMessage(const msstereo::PipelineResult& result,
                                   const msstereo::StereoGeometry& geometry,
                                   const std_msgs::Header& header);

/// The traversability grid as a nav_msgs/OccupancyGrid in `header`'s frame, which must be the
/// ground frame seen from above (groundTransform): its x = ground x (right), y = ground z
/// (forward), z = up. resolution = the cell size, origin = the grid's near-left corner (x_min,
/// z_min, 0), row 0 the nearest; values as traversability.pgm read by map_server (0 free or grass,
/// 100 solid, -1 unknown, vegetation_high per traversability.vegetation_high_in_map).
nav_msgs::OccupancyGridPtr occupancyGridMessage(const msstereo::TraversabilityMap& map,
                                                const std_msgs::Header& header);

/// The transform from the RGB optical frame (`header.frame_id`) to that ground frame
/// `child_frame`: origin on the fitted plane straight below the camera (-height * normal), x =
/// ground x (right), y = ground z (forward along the plane), z = the plane's normal (up).
geometry_msgs::TransformStamped groundTransform(const msstereo::GroundPlane& ground,
                                                const std_msgs::Header& header,
                                                const std::string& child_frame);

/// Fills `msg` with a copy of `image` (the one copy between the pipeline and the message).
void fillImage(sensor_msgs::Image& msg, const cv::Mat& image, const std::string& encoding,
               const std_msgs::Header& header);

/// A cv::Mat as a sensor_msgs/Image with the given encoding (fillImage).
sensor_msgs::ImagePtr imageMessage(const cv::Mat& image, const std::string& encoding,
                                   const std_msgs::Header& header);

}  // namespace msstereo_ros
