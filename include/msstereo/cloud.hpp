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

/// A cloud described by the images it is made of, for writing straight to a file without a PCL
/// cloud in between (no per-point allocation). Points, their order and colours are those of
/// makeClassifiedCloud (colour = PixelClass map, CV_8UC1) or makeRgbCloud (colour = BGR image,
/// CV_8UC3); the same input checks apply.
struct DisparityCloud {
  cv::Mat disparity;   ///< CV_32FC1, NaN / d <= 0 = no point
  cv::Mat colour;      ///< CV_8UC1 PixelClass map or CV_8UC3 BGR image, the disparity's size
  cv::Mat sky;         ///< empty, or CV_8UC1 of the disparity's size (255 = sky: no point)
  cv::Mat confidence;  ///< empty, or CV_32FC1 of the disparity's size
  StereoGeometry geometry;
};

/// Binary PCD with fields x y z rgb confidence (float, PCL's packed uint32 rgb, float), written
/// atomically. `confidence` is the matcher's value at the point's pixel; the field is always
/// there and holds NaN when DisparityCloud::confidence is empty, so every file has one layout.
/// pcl::io::loadPCDFile reads it into a PointXYZRGB cloud (the extra field is ignored).
void writeCloudPcd(const std::string& path, const DisparityCloud& cloud);

/// Binary little-endian PLY with properties x y z (float) red green blue (uchar) confidence
/// (float, NaN when there is none, as for PCD), written atomically; an empty cloud gives a valid
/// file with 0 vertices.
void writeCloudPly(const std::string& path, const DisparityCloud& cloud);

/// Writes PCL binary PCD, atomically.
void writeCloudPcd(const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud);

/// Writes binary PLY, atomically.
void writeCloudPly(const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud);

}  // namespace msstereo
