// The traversability grid as a nav_msgs/OccupancyGrid, and the ground frame it lies in as a tf.
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>

#include "msstereo/traversability_files.hpp"
#include "msstereo_ros/messages.hpp"
#include "traversability/ground_projection.hpp"

namespace msstereo_ros {

nav_msgs::OccupancyGridPtr occupancyGridMessage(const msstereo::TraversabilityMap& map,
                                                const std_msgs::Header& header) {
  const msstereo::TraversabilityGrid& g = map.grid;
  nav_msgs::OccupancyGridPtr msg(new nav_msgs::OccupancyGrid);
  msg->header = header;
  msg->info.map_load_time = header.stamp;
  msg->info.resolution = static_cast<float>(g.cell_size);
  msg->info.width = static_cast<std::uint32_t>(g.cols);
  msg->info.height = static_cast<std::uint32_t>(g.rows);
  // Cell (0, 0) is the grid's near-left corner; OccupancyGrid rows run along its frame's y, the
  // ground's z (forward), so the grid's row order (row 0 nearest) is kept as it is.
  msg->info.origin.position.x = g.x_min;
  msg->info.origin.position.y = g.z_min;
  msg->info.origin.position.z = 0.0;
  msg->info.origin.orientation.w = 1.0;
  msg->data.resize(static_cast<std::size_t>(g.rows) * g.cols);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      msg->data[static_cast<std::size_t>(r) * g.cols + c] = msstereo::occupancyValue(
          static_cast<msstereo::CellClass>(g.classes.at<std::uint8_t>(r, c)),
          map.config.vegetation_high_in_map);
  return msg;
}

geometry_msgs::TransformStamped groundTransform(const msstereo::GroundPlane& ground,
                                                const std_msgs::Header& header,
                                                const std::string& child_frame) {
  cv::Vec3d ex, ez;
  msstereo::traversability_detail::groundAxes(ground.normal, ex, ez);
  const cv::Vec3d& up = ground.normal;
  // The child's axes in the optical frame are the rotation's columns: x = ground x (right),
  // y = ground z (forward), z = ground y (up); right-handed, as tf requires (the ground frame
  // itself, x right, y up, z forward, is left-handed and cannot be a tf frame).
  const tf2::Matrix3x3 rotation(ex[0], ez[0], up[0], ex[1], ez[1], up[1], ex[2], ez[2], up[2]);
  tf2::Quaternion q;
  rotation.getRotation(q);
  geometry_msgs::TransformStamped t;
  t.header = header;
  t.child_frame_id = child_frame;
  // The ground origin: on the plane, straight below the camera along its normal.
  t.transform.translation.x = -ground.height_m * up[0];
  t.transform.translation.y = -ground.height_m * up[1];
  t.transform.translation.z = -ground.height_m * up[2];
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

}  // namespace msstereo_ros
