#include <ros/ros.h>

#include "garment_prediction/ros/ros_params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "cloth_sr_node");
  ros::NodeHandle nh, pnh("~");
  try {
    gp_ros::ClothSrNode node(nh, gp_ros::clothSrNodeConfigFromParams(pnh));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("cloth_sr_node: %s", e.what());
    return 1;
  }
  return 0;
}
