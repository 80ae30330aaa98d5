<library path="lib/libmsstereo_nodelet">
  <class name="msstereo/StereoNodelet" type="msstereo_ros::StereoNodelet"
         base_class_type="nodelet::Nodelet">
    <description>RGB + NIR stereo: disparity, points2, depth, ndvi, classes, rectified images.</description>
  </class>
</library>
