#pragma once
// garment_node: /smpl_pose -> skinned garment on /garment/mesh and /garment/marker (+ body marker).
// Every pose is validated; a rejected pose is logged (throttled) and counted, and the last good outputs stay
// published (the topics are latched). Nothing is computed for topics nobody listens to.

#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/Marker.h>
#include <ros/ros.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/garment_skinner.h"
#include "garment_prediction/core/pose_gate.h"
#include "garment_prediction/ros/rate_stats.h"

namespace gp_ros {

struct GarmentNodeConfig {
  std::string model = "skinning";     ///< garment predictor; "skinning" (LBS of the bound garment) for now
  std::string body_model_path;        ///< body model .h5
  std::string garment_path;           ///< garment mesh (OBJ or any format assimp reads), rest pose on that body
  std::string frame_id;               ///< output frame; empty = the input pose's frame
  bool publish_body = true;           ///< also publish the body as /garment/body_marker
  double marker_max_rate_hz = 30.0;   ///< markers are for eyes: throttled (0 = every pose)
  std::vector<double> garment_rgba = {0.85, 0.3, 0.25, 1.0};
  std::vector<double> body_rgba = {0.75, 0.75, 0.78, 1.0};
  gp::PoseGateConfig gate;            ///< pose limits and the accepted body_id
};

class GarmentNode {
 public:
  GarmentNode(ros::NodeHandle& nh, const GarmentNodeConfig& config);
  GarmentNode(const GarmentNode&) = delete;
  GarmentNode& operator=(const GarmentNode&) = delete;

 private:
  void onPose(const garment_prediction::SmplPose::ConstPtr& msg);
  void process(const garment_prediction::SmplPose& msg);
  void reject(const std::string& why);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  GarmentNodeConfig config_;
  std::unique_ptr<gp::SmplBody> body_;
  std::unique_ptr<gp::GarmentSkinner> skinner_;
  std::vector<uint32_t> garment_triangles_;
  std_msgs::ColorRGBA garment_color_, body_color_;

  ros::Subscriber pose_sub_;
  ros::Publisher mesh_pub_, marker_pub_, body_marker_pub_;
  diagnostic_updater::Updater diagnostics_;
  ros::Timer diagnostics_timer_;

  // Per-frame buffers, sized once.
  gp::MatrixX3fR V_garment_;
  gp::MatrixX3fR V_body_;
  gp::MatrixX3dR V_body_d_;
  garment_prediction::TriangleMesh mesh_msg_;
  visualization_msgs::Marker marker_msg_, body_marker_msg_;

  gp::PoseGate gate_;
  Throttle marker_throttle_;
  RateStats stats_;
};

}  // namespace gp_ros
