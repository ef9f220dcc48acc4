#include <ros/ros.h>

#include "garment_prediction/ros/ros_params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "smpl_pose_publisher");
  ros::NodeHandle nh, pnh("~");
  try {
    gp_ros::PosePublisher node(nh, gp_ros::posePublisherConfigFromParams(pnh));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("smpl_pose_publisher: %s", e.what());
    return 1;
  }
  return 0;
}
