#include "garment_prediction/ros/sequence_player.h"

#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"
#include "garment_prediction/core/multiprecision/multiprecision_sequence.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_ros {

SequencePlayer::SequencePlayer(ros::NodeHandle& nh, const SequencePlayerConfig& config) : config_(config) {
  const bool multiprecision = gp::H5Reader(config_.file).has("mp_labels");
  // Labels and their colours are the same every frame: filled once here (the fill functions leave them alone).
  if (multiprecision) {
    gp::MultiPrecisionSequence mp = gp::loadMultiPrecision(config_.file);
    sequence_ = std::move(mp.sequence);
    const std_msgs::ColorRGBA colors[3] = {makeColor(config_.low_rgba), makeColor(config_.medium_rgba),
                                           makeColor(config_.high_rgba)};
    for (const gp::Region r : mp.labels) mesh_msg_.values.push_back(static_cast<float>(r));
    const gp::MatrixX3iR& F = sequence_.rest.F;
    for (int f = 0; f < F.rows(); ++f) {
      for (int k = 0; k < 3; ++k) marker_msg_.colors.push_back(colors[static_cast<int>(mp.labels[F(f, k)])]);
    }
  } else {
    sequence_ = gp::loadSequence(config_.file);
  }
  if (config_.hold_frame >= static_cast<int>(sequence_.frames.size())) {
    throw gp::InputError("hold_frame " + std::to_string(config_.hold_frame) + " is past the file's " +
                         std::to_string(sequence_.frames.size()) + " frames");
  }
  if (config_.hold_frame >= 0) frame_ = config_.hold_frame;
  triangles_ = flattenTriangles(sequence_.rest.F);
  cloth_color_ = makeColor(config_.cloth_rgba);
  mesh_pub_ = nh.advertise<garment_prediction::TriangleMesh>("mesh", 2);
  marker_pub_ = nh.advertise<visualization_msgs::Marker>("marker", 2);
  if (!config_.body_model.empty()) {
    if (sequence_.poses.empty()) throw gp::InputError(config_.file + " has no poses to show body_model with");
    body_ = std::make_unique<gp::SmplBody>(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(config_.body_model)));
    body_color_ = makeColor(config_.body_rgba);
    body_pub_ = nh.advertise<visualization_msgs::Marker>("body_marker", 2);
  }
  const double period_s = 1.0 / (sequence_.fps * config_.speed);
  timer_ = nh.createSteadyTimer(ros::WallDuration(period_s), &SequencePlayer::onTick, this);
  ROS_INFO("sequence_player: %s, %zu frames of %d vertices at %.1f Hz%s", config_.file.c_str(), sequence_.frames.size(),
           static_cast<int>(sequence_.rest.V.rows()), 1.0 / period_s, multiprecision ? ", region labels" : "");
}

void SequencePlayer::onTick(const ros::SteadyTimerEvent&) {
  const size_t shown = frame_;
  const gp::MatrixX3fR& V = sequence_.frames[shown];
  if (config_.hold_frame < 0) frame_ = (frame_ + 1) % sequence_.frames.size();
  std_msgs::Header header;
  header.stamp = ros::Time::now();
  header.frame_id = config_.frame_id;
  if (mesh_pub_.getNumSubscribers() > 0) {
    fillMeshMsg(V, triangles_, header, mesh_msg_);
    mesh_pub_.publish(mesh_msg_);
  }
  if (marker_pub_.getNumSubscribers() > 0) {
    fillTriangleMarker(V, sequence_.rest.F, header, "sequence", 0, cloth_color_, marker_msg_);
    marker_pub_.publish(marker_msg_);
  }
  if (body_ && body_pub_.getNumSubscribers() > 0) {
    const gp::SmplPose& pose = sequence_.poses[shown];
    body_->setShape(pose.betas);
    body_->posedVertices(pose, body_->skeleton(pose), V_body_d_);
    V_body_ = V_body_d_.cast<float>();
    fillTriangleMarker(V_body_, body_->model().faces, header, "body", 0, body_color_, body_msg_);
    body_pub_.publish(body_msg_);
  }
}

}  // namespace gp_ros
