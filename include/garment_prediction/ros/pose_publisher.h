#pragma once
// smpl_pose_publisher: plays a motion (BVH file or procedural) on /smpl_pose and the 24 joint frames on tf2.
// By default at the motion's own frame rate (120 Hz for the CMU files), one message per frame; optionally
// resampled to another rate (poses interpolated), looping or stopping at the end. The joint frames are computed and
// sent only while /tf has a subscriber.

#include <array>
#include <memory>
#include <string>

#include <ros/ros.h>

#include "garment_prediction/core/motion/motion.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/body/smpl_body.h"

namespace gp_ros {

struct PosePublisherConfig {
  std::string motion;              ///< BVH path or procedural:walk | procedural:arm_raise | procedural:random
  std::string body_model_path;     ///< body whose joints the tf frames follow
  gp::MotionSourceConfig source;   ///< joint map and procedural parameters
  double rate_hz = 0.0;            ///< 0 = the motion's own rate [Hz]
  double speed = 1.0;              ///< playback speed factor
  bool loop = true;                ///< restart at the end, else stop publishing
  std::string frame_id = "world";  ///< frame of the poses and the tf parent
  std::string body_id;             ///< copied into every message
  /// Added to every pose's root translation (SMPL frame [m]): several bodies side by side (crowd.launch).
  std::array<double, 3> offset_m = {0.0, 0.0, 0.0};
  /// Move the motion so its first frame's root is over the origin (SMPL's x and z; the height kept), before
  /// offset_m: captures recorded anywhere in their room stand where the offset puts them.
  bool start_at_origin = false;
  bool publish_tf = true;
  std::string tf_prefix = "smpl";  ///< joint frames are <tf_prefix>/<smpl joint name>
  double start_delay_s = 0.5;      ///< wait before the first pose (lets subscribers connect) [s]
};

class PosePublisher {
 public:
  PosePublisher(ros::NodeHandle& nh, const PosePublisherConfig& config);
  PosePublisher(const PosePublisher&) = delete;
  PosePublisher& operator=(const PosePublisher&) = delete;

  long published() const { return published_; }

 private:
  void onTick(const ros::SteadyTimerEvent& event);

  PosePublisherConfig config_;
  std::unique_ptr<gp::SmplBody> body_;
  gp::Motion motion_;
  double rate_hz_ = 0.0;
  Eigen::Vector3d origin_shift_m_ = Eigen::Vector3d::Zero();  ///< added to every pose's root (offset_m, start_at_origin)
  long frame_ = 0;
  long published_ = 0;
  ros::Publisher pose_pub_;
  /// /tf, as tf2_ros::TransformBroadcaster advertises it, held here so the joints are computed only while someone
  /// listens (the broadcaster does not say).
  ros::Publisher tf_pub_;
  ros::SteadyTimer timer_;
};

}  // namespace gp_ros
