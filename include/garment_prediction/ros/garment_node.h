#pragma once
// garment_node: /smpl_pose -> garment on /garment/mesh and /garment/marker (+ body marker), by the subgraph GCN on
// the garment's multi-precision mesh (model "gcn") or by skinning the bound garment ("skinning").
// Every pose is validated; a rejected pose is logged (throttled) and counted, and the last good outputs stay
// published (the topics are latched). Nothing is computed for topics nobody listens to. The GCN's state restarts
// from the skinned garment when the stream restarts (stamps going back, a gap, a new body_id or shape, a root that
// jumps); a prediction that is not finite or explodes shows the skinned garment for that frame and re-seeds the
// state. Both are counted in the diagnostics.

#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/Marker.h>
#include <ros/ros.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/garment_skinner.h"
#include "garment_prediction/core/learn/gcn_predictor.h"
#include "garment_prediction/core/pose_gate.h"
#include "garment_prediction/ros/rate_stats.h"

namespace gp_ros {

struct GarmentNodeConfig {
  std::string model = "gcn";          ///< garment predictor: "gcn" (the subgraph GCN) or "skinning" (LBS only)
  std::string gcn_model_path;         ///< model "gcn": the trained model (.h5, gp train-gcn) made for `garment_path`
  int threads = 1;                    ///< threads of the GCN's fused pass, >= 1
  double max_gap_s = 0.25;            ///< a pose later than this after the previous one restarts the GCN state [s]
  double max_root_jump_m = 0.3;       ///< a root translation step larger than this restarts the GCN state [m]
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
  /// Garment vertices for `pose` into V_garment_ (GCN or skinning).
  void predict(const garment_prediction::SmplPose& msg, const gp::SmplPose& pose, const gp::Skeleton& skeleton);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  GarmentNodeConfig config_;
  std::unique_ptr<gp::SmplBody> body_;
  std::unique_ptr<gp::GarmentSkinner> skinner_;       ///< model "skinning"
  std::unique_ptr<gp::GcnPredictor> predictor_;      ///< model "gcn"
  const gp::TriangleMesh* output_mesh_ = nullptr;   ///< the mesh published (the garment's, or the model's)
  // The last pose the GCN stepped to: what a restart is judged against.
  bool have_last_ = false;
  double last_stamp_s_ = 0.0;
  std::string last_body_id_;
  Eigen::Vector3d last_trans_m_ = Eigen::Vector3d::Zero();
  long state_resets_ = 0, fallbacks_ = 0;
  std::string last_reset_;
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
