#include <ros/ros.h>

#include "garment_prediction/ros/ros_params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "garment_node");
  ros::NodeHandle nh, pnh("~");
  try {
    gp_ros::GarmentNode node(nh, gp_ros::garmentNodeConfigFromParams(pnh));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("garment_node: %s", e.what());
    return 1;
  }
  return 0;
}
