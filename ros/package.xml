<?xml version="1.0"?>
<package format="2">
  <name>msstereo</name>
  <version>0.1.0</version>
  <description>Multispectral (RGB + NIR) stereo: disparity, depth, organized clouds with NDVI and
    vegetation classes, a traversability OccupancyGrid, as a nodelet (msstereo/StereoNodelet) and a node (msstereo_node).</description>
  <maintainer email="msstereo@example.invalid">msstereo</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>sensor_msgs</depend>
  <depend>stereo_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>cv_bridge</depend>
  <depend>rosbag</depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
