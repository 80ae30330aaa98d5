// msstereo_node: the StereoNodelet as a plain ROS node (same parameters and topics), for
// launching without a nodelet manager. A bad parameter ends it with exit code 2, as the CLI.
#include <ros/ros.h>

#include <iostream>

#include "msstereo/types.hpp"
#include "stereo_nodelet.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "msstereo");
  nodelet::V_string my_argv(argv + 1, argv + argc);
  int code = 0;
  {
    msstereo_ros::StereoNodelet nodelet;
    try {
      nodelet.init(ros::this_node::getName(), ros::names::getRemappings(), my_argv);
    } catch (const msstereo::InputError&) {
      code = 2;  // already logged by the nodelet, with the message the CLI gives
    } catch (const std::exception&) {
      code = 1;
    }
    if (code == 0) ros::spin();
  }
  return code;
}
