#include <ros/ros.h>

#include "garment_prediction/ros/ros_params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "cloth_sim_node");
  ros::NodeHandle nh, pnh("~");
  try {
    gp_ros::ClothSimNode node(nh, gp_ros::clothSimNodeConfigFromParams(pnh));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("cloth_sim_node: %s", e.what());
    return 1;
  }
  return 0;
}
