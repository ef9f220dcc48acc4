#pragma once
// rosparam -> Config structs: the one place that knows parameter names (documented in config/*.yaml).
// A missing parameter keeps the struct's default; a parameter of the wrong type or range throws gp::InputError.

#include <ros/node_handle.h>

#include "garment_prediction/ros/cloth_sim_node.h"
#include "garment_prediction/ros/cloth_sr_node.h"
#include "garment_prediction/ros/garment_node.h"
#include "garment_prediction/ros/mesh_monitor.h"
#include "garment_prediction/ros/pose_publisher.h"
#include "garment_prediction/ros/sequence_player.h"
#include "garment_prediction/ros/tf_pose_source.h"

namespace gp_ros {

GarmentNodeConfig garmentNodeConfigFromParams(const ros::NodeHandle& pnh);
ClothSimNodeConfig clothSimNodeConfigFromParams(const ros::NodeHandle& pnh);
ClothSrNodeConfig clothSrNodeConfigFromParams(const ros::NodeHandle& pnh);
PosePublisherConfig posePublisherConfigFromParams(const ros::NodeHandle& pnh);
MeshMonitorConfig meshMonitorConfigFromParams(const ros::NodeHandle& pnh);
SequencePlayerConfig sequencePlayerConfigFromParams(const ros::NodeHandle& pnh);
TfPoseSourceConfig tfPoseSourceConfigFromParams(const ros::NodeHandle& pnh);

}  // namespace gp_ros
