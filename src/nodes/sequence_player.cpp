#include <ros/ros.h>

#include "garment_prediction/ros/ros_params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "sequence_player");
  ros::NodeHandle nh, pnh("~");
  try {
    gp_ros::SequencePlayer player(nh, gp_ros::sequencePlayerConfigFromParams(pnh));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("sequence_player: %s", e.what());
    return 1;
  }
  return 0;
}
