// The plugin library's registration, kept out of msstereo_ros so that the plain node does not
// register a plugin factory outside a plugin library.
#include <pluginlib/class_list_macros.hpp>

#include "stereo_nodelet.hpp"

PLUGINLIB_EXPORT_CLASS(msstereo_ros::StereoNodelet, nodelet::Nodelet)
