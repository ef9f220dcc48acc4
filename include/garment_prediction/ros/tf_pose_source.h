#pragma once
// tf_pose_source: a skeleton's frames on tf (a mocap driver, a pose estimator, a BVH played on tf) -> /smpl_pose.
// The frames are named by a joint map (joint_map.h) with an optional prefix; the skeleton's tree is read from tf
// once every mapped frame is there, the rest pose taken as SkeletonFrames says, and each tick retargets the latest
// instant all frames share and publishes it with that tf stamp. An instant already published is not sent again; a
// pose that fails the check (not finite, out of range) is dropped and counted, the node keeps running. /diagnostics
// reports the skeleton's state (waiting for frames, read), poses published and dropped, rate and latency (tf stamp
// to publication).

#include <memory>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/motion/joint_map.h"
#include "garment_prediction/core/motion/retarget.h"
#include "garment_prediction/core/motion/skeleton_frames.h"
#include "garment_prediction/ros/rate_stats.h"

namespace gp_ros {

struct TfPoseSourceConfig {
  std::string joint_map_path;      ///< SMPL joint -> skeleton frame name (config/joint_maps/*.yaml)
  std::string frame_prefix;        ///< prepended to every name of the map (e.g. "actor/")
  std::string world_frame = "world";  ///< the frame the skeleton moves in; its up axis is up_axis
  std::string up_axis;             ///< "" = the map's up_axis; else x | y | z | -x | -y | -z
  std::string rest_pose = "zero";  ///< zero | first (skeleton_frames.h)
  std::string body_model_path;     ///< body whose rest joints define the T-pose (HDF5)
  double rate_hz = 30.0;           ///< poses published at most at this rate [Hz], > 0
  std::string frame_id = "world";  ///< header frame of the published poses
  std::string body_id;             ///< copied into every message
};

class TfPoseSource {
 public:
  TfPoseSource(ros::NodeHandle& nh, const TfPoseSourceConfig& config);
  TfPoseSource(const TfPoseSource&) = delete;
  TfPoseSource& operator=(const TfPoseSource&) = delete;

  long published() const { return stats_.published; }
  long rejected() const { return stats_.rejected; }

 private:
  void onTick(const ros::SteadyTimerEvent& event);
  /// Reads the tree below the mapped root from tf; false (and a throttled log) while frames are missing.
  bool buildSkeleton();
  /// world_T_frame of every skeleton frame at the latest instant they share; false if not available.
  bool snapshot(ros::Time& stamp);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  TfPoseSourceConfig config_;
  gp::JointMap map_;
  std::unique_ptr<gp::SmplBody> body_;
  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
  std::vector<std::string> tf_frames_;  ///< the skeleton's frames on tf, root first
  std::unique_ptr<gp::SkeletonFrames> frames_;
  std::unique_ptr<gp::Retargeter> retargeter_;
  std::vector<Eigen::Isometry3d> world_T_frame_;
  std::vector<Eigen::Quaterniond> rotations_;
  ros::Time last_stamp_;
  RateStats stats_;
  std::string waiting_for_;  ///< what the skeleton still lacks on tf ("" once read)
  ros::Publisher pose_pub_;
  ros::SteadyTimer timer_;
  diagnostic_updater::Updater diagnostics_;
  ros::SteadyTimer diagnostics_timer_;
};

}  // namespace gp_ros
