// Point clouds from disparity (PCL). Points in metres in the rectified RGB camera frame
// (x right, y down, z forward). Pixels without disparity, with d <= 0 or inside the sky mask give
// no point. The sky mask is CV_8UC1 of the disparity's size, or an empty Mat for "no sky mask".
// Malformed inputs (types, sizes, geometry, class values) throw InputError.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <opencv2/core.hpp>
#include <string>

#include "msstereo/types.hpp"

namespace msstereo {

/// Cloud coloured by class: vegetation green (0,255,0), non-vegetation red (255,0,0), unknown
/// grey (128,128,128). Sky pixels (classes == kClassSky or sky mask != 0) are removed.
pcl::PointCloud<pcl::PointXYZRGB> makeClassifiedCloud(const cv::Mat& disparity,
                                                      const cv::Mat& classes, const cv::Mat& sky,
                                                      const StereoGeometry& geometry);

/// Cloud coloured by the (8-bit BGR) RGB image; sky removed.
pcl::PointCloud<pcl::PointXYZRGB> makeRgbCloud(const cv::Mat& disparity, const cv::Mat& rgb8,
                                               const cv::Mat& sky, const StereoGeometry& geometry);

/// Writes PCL binary PCD, atomically.
void writeCloudPcd(const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud);

/// Writes binary PLY, atomically.
void writeCloudPly(const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud);

}  // namespace msstereo
