// The nodes as nodelets (nodelet_plugins.xml): the same classes the standalone executables run, built on the
// nodelet's handles, so nodes in one manager pass messages by pointer. Each nodelet's callbacks run one at a time
// (getNodeHandle, not the multi-threaded handle); the manager's worker threads run different nodelets at once.

#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "garment_prediction/ros/ros_params.h"

namespace gp_ros {

/// A nodelet owning one `Node`, made in onInit from its private parameters; a configuration error is fatal for the
/// nodelet (logged with its name) and leaves the manager running.
template <class Node, class Config, Config (*FromParams)(const ros::NodeHandle&)>
class NodeNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      node_ = std::make_unique<Node>(getNodeHandle(), FromParams(getPrivateNodeHandle()));
    } catch (const std::exception& e) {
      NODELET_FATAL("%s: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<Node> node_;
};

using GarmentNodelet = NodeNodelet<GarmentNode, GarmentNodeConfig, &garmentNodeConfigFromParams>;
using PosePublisherNodelet = NodeNodelet<PosePublisher, PosePublisherConfig, &posePublisherConfigFromParams>;
using MeshMonitorNodelet = NodeNodelet<MeshMonitor, MeshMonitorConfig, &meshMonitorConfigFromParams>;

}  // namespace gp_ros

PLUGINLIB_EXPORT_CLASS(gp_ros::GarmentNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(gp_ros::PosePublisherNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(gp_ros::MeshMonitorNodelet, nodelet::Nodelet)
