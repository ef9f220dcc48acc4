#pragma once
// sequence_player: plays a sequence file (gp simulate, or gp multiprecision with its region labels) in a loop at
// its frame rate. Publishes `mesh` (TriangleMesh; `values` = region label per vertex, 0 low, 1 medium, 2 high, when
// the file has labels) and `marker` (TRIANGLE_LIST, coloured by region), relative to the node's namespace.
// With `body_model` set and a file that has poses (gp simulate's garment scenes), also `body_marker`: that model
// posed by each frame's pose (the plain model, without the scene's arm clearance). Publishes only while somebody
// listens.

#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/Marker.h>

#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/physics/cloth_sequence.h"

namespace gp_ros {

struct SequencePlayerConfig {
  std::string file;                   ///< .h5 from gp simulate or gp multiprecision
  std::string frame_id = "world";
  double speed = 1.0;                 ///< playback speed relative to the file's fps, > 0
  int hold_frame = -1;                ///< >= 0: show only this frame (still view), -1: play in a loop
  std::vector<double> low_rgba = {0.24, 0.43, 0.86, 1.0};
  std::vector<double> medium_rgba = {0.78, 0.78, 0.78, 1.0};
  std::vector<double> high_rgba = {0.88, 0.24, 0.18, 1.0};
  std::vector<double> cloth_rgba = {0.2, 0.45, 0.85, 1.0};  ///< files without labels
  std::string body_model;                                   ///< empty: no body; else a body model (.h5)
  std::vector<double> body_rgba = {0.75, 0.75, 0.78, 1.0};
};

class SequencePlayer {
 public:
  /// Loads the file; throws gp::FileError if it cannot be read.
  SequencePlayer(ros::NodeHandle& nh, const SequencePlayerConfig& config);
  SequencePlayer(const SequencePlayer&) = delete;
  SequencePlayer& operator=(const SequencePlayer&) = delete;

 private:
  void onTick(const ros::SteadyTimerEvent& event);

  SequencePlayerConfig config_;
  gp::ClothSequence sequence_;
  std::vector<uint32_t> triangles_;
  std_msgs::ColorRGBA cloth_color_, body_color_;
  std::unique_ptr<gp::SmplBody> body_;  ///< with body_model and poses
  gp::MatrixX3dR V_body_d_;
  gp::MatrixX3fR V_body_;
  ros::Publisher mesh_pub_, marker_pub_, body_pub_;
  ros::SteadyTimer timer_;
  size_t frame_ = 0;
  garment_prediction::TriangleMesh mesh_msg_;  ///< values: region labels, set once
  visualization_msgs::Marker marker_msg_;      ///< colors: per face corner by region, set once
  visualization_msgs::Marker body_msg_;
};

}  // namespace gp_ros
