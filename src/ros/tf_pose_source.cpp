#include "garment_prediction/ros/tf_pose_source.h"

#include <algorithm>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/core/body/pose_gate.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_ros {


TfPoseSource::TfPoseSource(ros::NodeHandle& nh, const TfPoseSourceConfig& config)
    : config_(config), map_(gp::loadJointMap(config.joint_map_path)), listener_(buffer_) {
  if (!config_.up_axis.empty()) map_.up = gp::parseAxis(config_.up_axis);
  if (!(config_.rate_hz > 0)) throw gp::InputError("rate_hz must be positive");
  body_ = std::make_unique<gp::SmplBody>(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(config_.body_model_path)));
  pose_pub_ = nh.advertise<garment_prediction::SmplPose>("smpl_pose", 16);
  ROS_INFO("tf_pose_source: skeleton '%s%s' in '%s', rest pose '%s', at most %.1f Hz", config_.frame_prefix.c_str(),
           map_.skeleton_joint[0].c_str(), config_.world_frame.c_str(), config_.rest_pose.c_str(), config_.rate_hz);
  timer_ = nh.createSteadyTimer(ros::WallDuration(1.0 / config_.rate_hz), &TfPoseSource::onTick, this);
  diagnostics_.setHardwareID("tf_pose_source");
  diagnostics_.add("tf skeleton", this, &TfPoseSource::diagnose);
  diagnostics_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
    diagnostics_.force_update();
  });
}

void TfPoseSource::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  if (!retargeter_) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "waiting for " + waiting_for_ + " on tf");
  } else if (stats_.rejected > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "dropped: " + stats_.last_rejection);
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "streaming");
  }
  status.add("skeleton frames", frames_ ? frames_->names().size() : 0);
  status.add("poses published", stats_.published);
  status.add("poses dropped", stats_.rejected);
  status.add("pose rate [Hz]", stats_.rateHz());
  status.add("latency mean [ms]", stats_.meanLatencyMs());
  status.add("latency max [ms]", stats_.maxLatencyMs());
  stats_.reset();
}

bool TfPoseSource::buildSkeleton() {
  // The whole tree below the mapped root, as a BVH has it: the joints between mapped ones matter to the rotations,
  // and a joint's children to its rest alignment.
  const std::string root = config_.frame_prefix + map_.skeleton_joint[0];
  waiting_for_ = "the root frame '" + root + "'";
  if (!buffer_._frameExists(root)) {
    ROS_WARN_THROTTLE(5.0, "tf_pose_source: waiting for the root frame '%s' on tf", root.c_str());
    return false;
  }
  std::vector<std::string> all;
  buffer_._getFrameStrings(all);
  std::vector<std::pair<std::string, std::string>> child_parent;
  for (const std::string& f : all) {
    std::string parent;
    if (buffer_._getParent(f, ros::Time(0), parent)) child_parent.emplace_back(f, parent);
  }
  std::vector<std::string> names = {root};
  std::vector<int> parents = {-1};
  for (size_t i = 0; i < names.size(); ++i) {
    for (const auto& [child, parent] : child_parent) {
      if (parent == names[i]) names.push_back(child), parents.push_back(static_cast<int>(i));
    }
  }
  for (int j = 0; j < gp::kNumJoints; ++j) {
    const std::string f = config_.frame_prefix + map_.skeleton_joint[j];
    if (!map_.mapped(j) || std::find(names.begin(), names.end(), f) != names.end()) continue;
    waiting_for_ = "frame '" + f + "' below '" + root + "'";
    ROS_WARN_THROTTLE(5.0, "tf_pose_source: waiting for frame '%s' (SMPL %s) below '%s' on tf", f.c_str(),
                      gp::smplJointNames()[j].c_str(), root.c_str());
    return false;
  }
  std::vector<std::string> skeleton_names = names;  // the map's names, without the prefix
  for (std::string& n : skeleton_names) {
    if (n.rfind(config_.frame_prefix, 0) == 0) n = n.substr(config_.frame_prefix.size());
  }
  frames_ = std::make_unique<gp::SkeletonFrames>(skeleton_names, parents,
                                                 gp::parseRestPoseSource(config_.rest_pose));
  tf_frames_ = names;
  world_T_frame_.resize(names.size());
  ros::Time stamp;
  if (!snapshot(stamp)) {
    frames_.reset();
    return false;
  }
  retargeter_ = std::make_unique<gp::Retargeter>(frames_->calibrate(world_T_frame_), map_, *body_);
  ROS_INFO("tf_pose_source: skeleton of %zu frames read from tf, rest pose %s", names.size(),
           config_.rest_pose == "first" ? "taken now" : "at zero rotations");
  return true;
}

bool TfPoseSource::snapshot(ros::Time& stamp) {
  const std::vector<std::string>& names = tf_frames_;
  try {
    // The latest instant all frames have: the oldest of their latest stamps.
    stamp = ros::TIME_MAX;
    for (const std::string& n : names) {
      const ros::Time t = buffer_.lookupTransform(config_.world_frame, n, ros::Time(0)).header.stamp;
      if (!t.isZero()) stamp = std::min(stamp, t);
    }
    if (stamp == ros::TIME_MAX) stamp = ros::Time(0);  // all static
    for (size_t k = 0; k < names.size(); ++k) {
      world_T_frame_[k] =
          fromMsg(buffer_.lookupTransform(config_.world_frame, names[k], stamp).transform);
    }
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "tf_pose_source: %s", e.what());
    return false;
  }
  return true;
}

void TfPoseSource::onTick(const ros::SteadyTimerEvent&) {
  try {
    if (!retargeter_ && !buildSkeleton()) return;
    ros::Time stamp;
    if (!snapshot(stamp) || (stats_.published + stats_.rejected > 0 && stamp <= last_stamp_)) return;
    ++stats_.received;
    last_stamp_ = stamp;
    frames_->rotations(world_T_frame_, rotations_);
    gp::SmplPose pose;
    retargeter_->retarget(rotations_, world_T_frame_[0].translation(), pose);
    const std::string problem = gp::checkPose(pose);
    if (!problem.empty()) {
      ++stats_.rejected;
      stats_.last_rejection = problem;
      ROS_WARN_THROTTLE(5.0, "tf_pose_source: dropped the pose at %.3f: %s (%ld dropped)", stamp.toSec(),
                        problem.c_str(), stats_.rejected);
      return;
    }
    std_msgs::Header header;
    header.stamp = stamp;
    header.frame_id = config_.frame_id;
    pose_pub_.publish(toMsg(pose, header, config_.body_id));
    stats_.onPublished(stamp);
  } catch (const std::exception& e) {
    // A skeleton that cannot be retargeted (bad map, degenerate rest) is reported and retried, not fatal to the rest.
    ++stats_.rejected;
    stats_.last_rejection = e.what();
    ROS_ERROR_THROTTLE(5.0, "tf_pose_source: %s", e.what());
    retargeter_.reset();
    frames_.reset();
  }
}

}  // namespace gp_ros
