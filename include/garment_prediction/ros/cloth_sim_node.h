#pragma once
// cloth_sim_node: runs a cloth scene live at its frame rate and publishes the simulated cloth.
// Grid scenes (flag, cloth_ball, ...) publish /cloth/lowres_mesh and /cloth/lowres_marker. Garment scenes
// driven by /smpl_pose (the physics baseline of garment.launch model:=physics) publish /garment/mesh,
// /garment/marker and /garment/body_marker instead, stamped with the pose they simulated to: the poses are played
// in simulated time (PosePlayback), so a step slower than the stream makes the output lag, not the motion faster.

#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/Marker.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/body/pose_gate.h"
#include "garment_prediction/core/motion/pose_playback.h"
#include "garment_prediction/ros/rate_stats.h"

namespace gp_ros {

struct ClothSimNodeConfig {
  std::string scene_path;             ///< config/scenes/<name>.yaml
  std::string package_dir;            ///< resolves relative paths in the scene
  /// The live quality: the solver method ("" = the scene's; xpbd, projective, vbd, newton), substeps and sweeps per
  /// substep (0 = the scene's).
  std::string method;
  int substeps = 0;
  int stretch_iterations = 0;
  int resolution = 0;                 ///< grid scenes: N x N vertices; 0 = the scene's
  std::string garment;                ///< garment scenes: the live garment's OBJ, or relative to package_dir ("" = the scene's)
  bool drive_from_topic = false;      ///< garment scenes: follow /smpl_pose instead of the scene's motion
  std::string frame_id = "world";
  double marker_max_rate_hz = 30.0;   ///< 0 = every frame
  std::vector<double> cloth_rgba = {0.2, 0.45, 0.85, 1.0};
  std::vector<double> body_rgba = {0.75, 0.75, 0.78, 1.0};
  gp::PoseGateConfig gate;            ///< pose limits and the accepted body_id
  /// Driven from the topic: behind the newest pose by more than this, the garment restarts at rest there [s], > 0.
  double max_lag_s = 1.0;
};

class ClothSimNode {
 public:
  ClothSimNode(ros::NodeHandle& nh, const ClothSimNodeConfig& config);
  ClothSimNode(const ClothSimNode&) = delete;
  ClothSimNode& operator=(const ClothSimNode&) = delete;

 private:
  void onTick(const ros::SteadyTimerEvent& event);
  void onPose(const garment_prediction::SmplPose::ConstPtr& msg);
  void publish(const ros::Time& stamp);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ClothSimNodeConfig config_;
  std::unique_ptr<gp::ClothScene> scene_;
  bool garment_ = false;
  std::vector<uint32_t> triangles_;
  std_msgs::ColorRGBA cloth_color_, body_color_;
  ros::Publisher mesh_pub_, marker_pub_, body_marker_pub_;
  ros::Subscriber pose_sub_;
  ros::SteadyTimer timer_;
  diagnostic_updater::Updater diagnostics_;
  ros::Timer diagnostics_timer_;

  ros::Time pose_stamp_;
  gp::PoseGate gate_;
  std::unique_ptr<gp::PosePlayback> playback_;
  gp::MatrixX3fR V_;
  gp::MatrixX3dR V_body_;
  gp::MatrixX3fR V_body_f_;
  garment_prediction::TriangleMesh mesh_msg_;
  visualization_msgs::Marker marker_msg_, body_marker_msg_;
  Throttle marker_throttle_;
  double step_ms_sum_ = 0.0, step_ms_max_ = 0.0;
  long steps_ = 0;
  RateStats stats_;
};

}  // namespace gp_ros
