#include <ros/ros.h>

#include "garment_prediction/ros/ros_params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "mesh_monitor");
  ros::NodeHandle nh, pnh("~");
  try {
    gp_ros::MeshMonitor node(nh, gp_ros::meshMonitorConfigFromParams(pnh));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("mesh_monitor: %s", e.what());
    return 1;
  }
  return 0;
}
