#include <ros/ros.h>

#include "garment_prediction/ros/ros_params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "tf_pose_source");
  ros::NodeHandle nh, pnh("~");
  try {
    gp_ros::TfPoseSource node(nh, gp_ros::tfPoseSourceConfigFromParams(pnh));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("tf_pose_source: %s", e.what());
    return 1;
  }
  return 0;
}
