#pragma once
// cloth_sr_node: super-resolution of a streamed coarse cloth simulation. Subscribes to /cloth/lowres_mesh (from
// cloth_sim_node), keeps the model's window of coarse frames (gp::SrPredictor) and publishes the fine mesh on
// /cloth/mesh and /cloth/marker, stamped with the coarse frame it reconstructs (the window's centre: two frames
// back with the shipped 5-frame models; the newest with a causal model). The marker can be shifted
// (display_offset_m) so that rviz shows the coarse and the fine cloth side by side; the mesh is never shifted.
// A change of the coarse mesh, a gap or a backwards stamp restarts the window, non-finite input is rejected: each is
// logged (throttled) and counted on /diagnostics, and the last good fine mesh stays published (latched).
// With nobody subscribed the window is still kept (sampling is cheap) but nothing is predicted.

#include <memory>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/Marker.h>

#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/learn/sr/sr_predictor.h"
#include "garment_prediction/ros/rate_stats.h"

namespace gp_ros {

struct ClothSrNodeConfig {
  std::string model_path;                     ///< models/<scene>_sr.h5 (gp train-sr)
  gp::SrPredictorConfig predictor;            ///< threads, max_gap_s, smoothing
  double marker_max_rate_hz = 30.0;           ///< 0 = every frame
  std::vector<double> cloth_rgba = {0.85, 0.35, 0.2, 1.0};
  std::vector<double> display_offset_m = {0.0, -1.8, 0.0};  ///< marker shift in the mesh's frame (ROS, z up) [m]
};

class ClothSrNode {
 public:
  ClothSrNode(ros::NodeHandle& nh, const ClothSrNodeConfig& config);
  ClothSrNode(const ClothSrNode&) = delete;
  ClothSrNode& operator=(const ClothSrNode&) = delete;

 private:
  void onMesh(const garment_prediction::TriangleMesh::ConstPtr& msg);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ClothSrNodeConfig config_;
  std::unique_ptr<gp::SrPredictor> predictor_;
  std::vector<uint32_t> triangles_;
  std_msgs::ColorRGBA color_;
  ros::Publisher mesh_pub_, marker_pub_;
  ros::Subscriber sub_;
  diagnostic_updater::Updater diagnostics_;
  ros::Timer diagnostics_timer_;
  std::string frame_id_;
  gp::MatrixX3fR V_;
  gp::MatrixX3iR F_;
  garment_prediction::TriangleMesh mesh_msg_;
  visualization_msgs::Marker marker_msg_;
  Throttle marker_throttle_;
  RateStats stats_;
  long restarts_ = 0;
  std::string last_restart_;
  double work_ms_sum_ = 0.0, work_ms_max_ = 0.0;
  long work_n_ = 0;
};

}  // namespace gp_ros
