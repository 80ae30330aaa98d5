// Pipeline results as ROS messages: disparity, organized cloud, depth, plain images.
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "msstereo_ros/messages.hpp"

namespace msstereo_ros {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The point of pixel (u, v), exactly as makeRgbCloud computes it (host/cloud/make_cloud.cpp), or
// false where that cloud has no point.
struct Reprojection {
  double f, fb, cx, cy;
  Reprojection(const msstereo::StereoGeometry& g, cv::Size size)
      : f(g.focal_px),
        fb(g.focal_px * g.baseline_m),
        cx(g.principalX(size.width)),
        cy(g.principalY(size.height)) {}
  bool point(int u, int v, float d, bool sky, float& x, float& y, float& z) const {
    if (!(d > 0.0f) || !std::isfinite(d) || sky) return false;
    const double depth = fb / d;
    x = static_cast<float>((u - cx) * depth / f);
    y = static_cast<float>((v - cy) * depth / f);
    z = static_cast<float>(depth);
    return true;
  }
};

}  // namespace

void fillImage(sensor_msgs::Image& msg, const cv::Mat& image, const std::string& encoding,
               const std_msgs::Header& header) {
  msg.header = header;
  msg.height = static_cast<std::uint32_t>(image.rows);
  msg.width = static_cast<std::uint32_t>(image.cols);
  msg.encoding = encoding;
  msg.is_bigendian = 0;
  const std::size_t row = image.cols * image.elemSize();
  msg.step = static_cast<std::uint32_t>(row);
  msg.data.resize(row * image.rows);
  for (int y = 0; y < image.rows; ++y) std::memcpy(&msg.data[y * row], image.ptr(y), row);
}

sensor_msgs::ImagePtr imageMessage(const cv::Mat& image, const std::string& encoding,
                                   const std_msgs::Header& header) {
  sensor_msgs::ImagePtr msg(new sensor_msgs::Image);
  fillImage(*msg, image, encoding, header);
  return msg;
}

stereo_msgs::DisparityImagePtr disparityMessage(const msstereo::PipelineResult& result,
                                                const msstereo::StereoGeometry& geometry,
                                                int max_disparity, double delta_d,
                                                const std_msgs::Header& header) {
  stereo_msgs::DisparityImagePtr msg(new stereo_msgs::DisparityImage);
  msg->header = header;
  fillImage(msg->image, result.disparity, sensor_msgs::image_encodings::TYPE_32FC1, header);
  msg->f = static_cast<float>(geometry.focal_px);
  msg->T = static_cast<float>(geometry.baseline_m);
  msg->min_disparity = 0.0f;
  msg->max_disparity = static_cast<float>(max_disparity);
  msg->delta_d = static_cast<float>(delta_d);
  // stereo_image_proc reports the window outside which its matcher cannot give a disparity;
  // here that is everything outside the exclusion zones (borders, no-overlap band, gray card),
  // widened to every pixel that has one: the fill stage also gives the border pixels a guess.
  cv::Rect window(0, 0, result.disparity.cols, result.disparity.rows);
  if (!result.excluded.empty()) {
    cv::Mat possible = result.excluded == 0;
    cv::bitwise_or(possible, result.disparity == result.disparity, possible);
    window = cv::countNonZero(possible) > 0 ? cv::boundingRect(possible) : cv::Rect();
  }
  msg->valid_window.x_offset = static_cast<std::uint32_t>(window.x);
  msg->valid_window.y_offset = static_cast<std::uint32_t>(window.y);
  msg->valid_window.width = static_cast<std::uint32_t>(window.width);
  msg->valid_window.height = static_cast<std::uint32_t>(window.height);
  msg->valid_window.do_rectify = false;
  return msg;
}

sensor_msgs::PointCloud2Ptr cloudMessage(const msstereo::PipelineResult& result,
                                         const msstereo::StereoGeometry& geometry,
                                         const std_msgs::Header& header) {
  const cv::Mat& disp = result.disparity;
  sensor_msgs::PointCloud2Ptr msg(new sensor_msgs::PointCloud2);
  msg->header = header;
  msg->height = static_cast<std::uint32_t>(disp.rows);
  msg->width = static_cast<std::uint32_t>(disp.cols);
  msg->is_dense = false;
  msg->is_bigendian = false;
  sensor_msgs::PointCloud2Modifier modifier(*msg);
  using PF = sensor_msgs::PointField;
  modifier.setPointCloud2Fields(7, "x", 1, PF::FLOAT32, "y", 1, PF::FLOAT32, "z", 1, PF::FLOAT32,
                                "rgb", 1, PF::FLOAT32, "ndvi", 1, PF::FLOAT32, "class", 1,
                                PF::UINT8, "confidence", 1, PF::FLOAT32);
  modifier.resize(static_cast<std::size_t>(disp.rows) * disp.cols);
  // setPointCloud2Fields sets width to the point count; keep the image's organization.
  msg->height = static_cast<std::uint32_t>(disp.rows);
  msg->width = static_cast<std::uint32_t>(disp.cols);
  msg->row_step = msg->width * msg->point_step;

  const Reprojection reprojection(geometry, disp.size());
  const bool has_confidence = !result.confidence.empty();
  std::uint8_t* data = msg->data.data();
  const std::uint32_t step = msg->point_step, off_x = msg->fields[0].offset,
                      off_rgb = msg->fields[3].offset, off_ndvi = msg->fields[4].offset,
                      off_class = msg->fields[5].offset, off_conf = msg->fields[6].offset;
  // Rows in parallel: at 1280x1024 this is 37 MB, a noticeable share of a frame otherwise.
  cv::parallel_for_(cv::Range(0, disp.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* d = disp.ptr<float>(v);
      const uchar* sky = result.sky.empty() ? nullptr : result.sky.ptr<uchar>(v);
      const cv::Vec3b* bgr = result.rgb8.ptr<cv::Vec3b>(v);
      const float* ndvi = result.ndvi.ptr<float>(v);
      const uchar* cls = result.classes.ptr<uchar>(v);
      const float* conf = has_confidence ? result.confidence.ptr<float>(v) : nullptr;
      std::uint8_t* p = data + static_cast<std::size_t>(v) * disp.cols * step;
      for (int u = 0; u < disp.cols; ++u, p += step) {
        float xyz[3] = {kNaN, kNaN, kNaN};
        reprojection.point(u, v, d[u], sky != nullptr && sky[u] != 0, xyz[0], xyz[1], xyz[2]);
        std::memcpy(p + off_x, xyz, sizeof xyz);
        const std::uint32_t packed = (static_cast<std::uint32_t>(bgr[u][2]) << 16) |
                                     (static_cast<std::uint32_t>(bgr[u][1]) << 8) | bgr[u][0];
        std::memcpy(p + off_rgb, &packed, 4);
        std::memcpy(p + off_ndvi, &ndvi[u], 4);
        p[off_class] = cls[u];
        const float c = conf != nullptr ? conf[u] : kNaN;
        std::memcpy(p + off_conf, &c, 4);
      }
    }
  });
  return msg;
}

sensor_msgs::ImagePtr depthMessage(const msstereo::PipelineResult& result,
                                   const msstereo::StereoGeometry& geometry,
                                   const std_msgs::Header& header) {
  const cv::Mat& disp = result.disparity;
  sensor_msgs::ImagePtr msg(new sensor_msgs::Image);
  msg->header = header;
  msg->height = static_cast<std::uint32_t>(disp.rows);
  msg->width = static_cast<std::uint32_t>(disp.cols);
  msg->encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  msg->is_bigendian = 0;
  msg->step = static_cast<std::uint32_t>(disp.cols * sizeof(float));
  msg->data.resize(static_cast<std::size_t>(msg->step) * disp.rows);
  // Written in place (no intermediate image), rows in parallel.
  cv::Mat depth(disp.rows, disp.cols, CV_32FC1, msg->data.data(), msg->step);
  const Reprojection reprojection(geometry, disp.size());
  cv::parallel_for_(cv::Range(0, disp.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* d = disp.ptr<float>(v);
      const uchar* sky = result.sky.empty() ? nullptr : result.sky.ptr<uchar>(v);
      float* z = depth.ptr<float>(v);
      for (int u = 0; u < disp.cols; ++u) {
        float x, y;
        if (!reprojection.point(u, v, d[u], sky != nullptr && sky[u] != 0, x, y, z[u])) z[u] = kNaN;
      }
    }
  });
  return msg;
}

}  // namespace msstereo_ros
