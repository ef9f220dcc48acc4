#include "garment_prediction/ros/pose_publisher.h"

#include <tf2_msgs/TFMessage.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_ros {

PosePublisher::PosePublisher(ros::NodeHandle& nh, const PosePublisherConfig& config) : config_(config) {
  body_ = std::make_unique<gp::SmplBody>(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(config_.body_model_path)));
  gp::RetargetReport report;
  motion_ = gp::openMotion(config_.motion, *body_, config_.source, &report);
  if (motion_.frames.empty()) throw gp::InputError("motion '" + config_.motion + "' has no frames");
  rate_hz_ = config_.rate_hz > 0 ? config_.rate_hz : motion_.fps;
  origin_shift_m_ = Eigen::Vector3d(config_.offset_m[0], config_.offset_m[1], config_.offset_m[2]);
  if (config_.start_at_origin) {
    origin_shift_m_.x() -= motion_.frames.front().trans_m.x();
    origin_shift_m_.z() -= motion_.frames.front().trans_m.z();
  }
  if (!(config_.speed > 0)) throw gp::InputError("speed must be positive");
  pose_pub_ = nh.advertise<garment_prediction::SmplPose>("smpl_pose", 16);
  if (config_.publish_tf) tf_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf", 100);
  ROS_INFO("smpl_pose_publisher: %s, %zu frames at %.2f Hz, publishing at %.2f Hz%s", config_.motion.c_str(),
           motion_.frames.size(), motion_.fps, rate_hz_, config_.loop ? ", looping" : "");
  ros::WallDuration(config_.start_delay_s).sleep();
  timer_ = nh.createSteadyTimer(ros::WallDuration(1.0 / rate_hz_), &PosePublisher::onTick, this);
}

void PosePublisher::onTick(const ros::SteadyTimerEvent&) {
  const double t = config_.speed * frame_ / rate_hz_;
  if (!config_.loop && t > motion_.durationS() + 1e-9) {
    timer_.stop();
    ROS_INFO("smpl_pose_publisher: motion finished after %ld poses", published_);
    return;
  }
  // Playing at the motion's own rate and speed 1 uses the frames themselves, without interpolation.
  const bool native = config_.rate_hz <= 0 && config_.speed == 1.0;
  gp::SmplPose pose = native ? motion_.frames[frame_ % motion_.frames.size()] : motion_.sample(t, config_.loop);
  pose.trans_m += origin_shift_m_;
  ++frame_;
  std_msgs::Header header;
  header.stamp = ros::Time::now();
  header.frame_id = config_.frame_id;
  pose_pub_.publish(toMsg(pose, header, config_.body_id));
  ++published_;
  if (tf_pub_ && tf_pub_.getNumSubscribers() > 0) {
    if (pose.betas != body_->betas()) body_->setShape(pose.betas);
    tf2_msgs::TFMessage joints;
    joints.transforms = jointTransforms(body_->skeleton(pose), header, config_.tf_prefix);
    tf_pub_.publish(joints);
  }
}

}  // namespace gp_ros
