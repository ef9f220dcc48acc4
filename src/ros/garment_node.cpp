#include "garment_prediction/ros/garment_node.h"

#include "garment_prediction/core/error.h"
#include "garment_prediction/core/mesh_io.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_ros {

GarmentNode::GarmentNode(ros::NodeHandle& nh, const GarmentNodeConfig& config)
    : config_(config), gate_(config.gate), marker_throttle_(config.marker_max_rate_hz) {
  body_ = std::make_unique<gp::SmplBody>(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(config_.body_model_path)));
  const gp::TriangleMesh garment = gp::loadMesh(config_.garment_path);
  if (config_.model == "gcn") {
    auto model = std::make_shared<const gp::GcnModel>(gp::loadGcnModel(config_.gcn_model_path));
    gp::checkModelFitsGarment(*model, garment, "model " + config_.gcn_model_path, "garment " + config_.garment_path);
    gp::GcnPredictorConfig pc;
    pc.threads = config_.threads;
    predictor_ = std::make_unique<gp::GcnPredictor>(model, *body_, pc);
    output_mesh_ = &predictor_->mesh();
  } else {
    skinner_ = std::make_unique<gp::GarmentSkinner>(*body_, garment);
    output_mesh_ = &skinner_->restMesh();
  }
  garment_triangles_ = flattenTriangles(output_mesh_->F);
  garment_color_ = makeColor(config_.garment_rgba);
  body_color_ = makeColor(config_.body_rgba);

  mesh_pub_ = nh.advertise<garment_prediction::TriangleMesh>("garment/mesh", 4, true);
  marker_pub_ = nh.advertise<visualization_msgs::Marker>("garment/marker", 2, true);
  if (config_.publish_body) body_marker_pub_ = nh.advertise<visualization_msgs::Marker>("garment/body_marker", 2, true);
  pose_sub_ = nh.subscribe("smpl_pose", 16, &GarmentNode::onPose, this, ros::TransportHints().tcpNoDelay());

  diagnostics_.setHardwareID("garment_node");
  diagnostics_.add("garment", this, &GarmentNode::diagnose);
  diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { diagnostics_.update(); });
  ROS_INFO("garment_node: %s by %s (%d vertices, %zu triangles) on %s", config_.garment_path.c_str(),
           config_.model == "gcn" ? ("the GCN " + config_.gcn_model_path).c_str() : "skinning",
           static_cast<int>(output_mesh_->V.rows()), garment_triangles_.size() / 3, config_.body_model_path.c_str());
}

void GarmentNode::onPose(const garment_prediction::SmplPose::ConstPtr& msg) {
  ++stats_.received;
  try {
    process(*msg);
  } catch (const std::exception& e) {
    reject(std::string("processing failed: ") + e.what());
  }
}

void GarmentNode::reject(const std::string& why) {
  ++stats_.rejected;
  stats_.last_rejection = why;
  ROS_WARN_THROTTLE(1.0, "garment_node: rejected pose (%ld so far): %s", stats_.rejected, why.c_str());
}

void GarmentNode::process(const garment_prediction::SmplPose& msg) {
  const gp::SmplPose pose = fromMsg(msg);
  const std::string why = gate_.admit(pose, msg.body_id, msg.header.stamp.toSec());
  if (!why.empty()) return reject(why);

  const bool want_mesh = mesh_pub_.getNumSubscribers() > 0;
  const ros::WallTime now = ros::WallTime::now();
  const bool marker_due = marker_throttle_.due(now);
  const bool want_marker = marker_due && marker_pub_.getNumSubscribers() > 0;
  const bool want_body = marker_due && config_.publish_body && body_marker_pub_.getNumSubscribers() > 0;
  if (!want_mesh && !want_marker && !want_body) {
    ++stats_.skipped_no_subscriber;
    return;
  }

  const bool shape_changed = pose.betas != body_->betas();
  if (shape_changed) {
    body_->setShape(pose.betas);
    if (skinner_) skinner_->refreshShape();
    if (predictor_) {
      predictor_->refreshShape(pose);
      have_last_ = false;
    }
  }
  const gp::Skeleton skeleton = body_->skeleton(pose);
  std_msgs::Header header = msg.header;
  if (!config_.frame_id.empty()) header.frame_id = config_.frame_id;

  if (want_mesh || want_marker) predict(msg, pose, skeleton);
  if (want_mesh) {
    fillMeshMsg(V_garment_, garment_triangles_, header, mesh_msg_);
    mesh_pub_.publish(mesh_msg_);
    stats_.onPublished(msg.header.stamp);
  }
  if (want_marker || want_body) marker_throttle_.mark(now);
  if (want_marker) {
    fillTriangleMarker(V_garment_, output_mesh_->F, header, "garment", 0, garment_color_, marker_msg_);
    marker_pub_.publish(marker_msg_);
  }
  if (want_body) {
    body_->posedVertices(pose, skeleton, V_body_d_);
    V_body_ = V_body_d_.cast<float>();
    fillTriangleMarker(V_body_, body_->model().faces, header, "body", 0, body_color_, body_marker_msg_);
    body_marker_pub_.publish(body_marker_msg_);
  }
}

void GarmentNode::predict(const garment_prediction::SmplPose& msg, const gp::SmplPose& pose,
                          const gp::Skeleton& skeleton) {
  if (skinner_) {
    skinner_->skin(pose, skeleton, V_garment_);
    return;
  }
  const double stamp_s = msg.header.stamp.toSec();
  std::string restart;
  if (!have_last_) {
    restart = "first pose";
  } else if (gate_.restarted()) {
    restart = "stamps went back (a new stream)";
  } else if (stamp_s - last_stamp_s_ > config_.max_gap_s) {
    restart = "gap of " + std::to_string(stamp_s - last_stamp_s_) + " s";
  } else if (msg.body_id != last_body_id_) {
    restart = "body_id changed to '" + msg.body_id + "'";
  } else if ((pose.trans_m - last_trans_m_).norm() > config_.max_root_jump_m) {
    restart = "root jumped " + std::to_string((pose.trans_m - last_trans_m_).norm()) + " m";
  }
  if (!restart.empty()) {
    predictor_->reset(pose);
    if (have_last_) {
      ++state_resets_;
      last_reset_ = restart;
      ROS_INFO_THROTTLE(1.0, "garment_node: GCN state restarted from the skinned garment: %s", restart.c_str());
    }
  }
  if (!predictor_->step(pose, V_garment_)) {
    ++fallbacks_;
    ROS_WARN_THROTTLE(1.0, "garment_node: GCN prediction rejected (not finite or beyond range): skinned garment shown, "
                           "state re-seeded (%ld so far)", fallbacks_);
  }
  have_last_ = true;
  last_stamp_s_ = stamp_s;
  last_body_id_ = msg.body_id;
  last_trans_m_ = pose.trans_m;
}

void GarmentNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  if (stats_.rejected > 0 && !stats_.last_rejection.empty()) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "rejected poses: " + stats_.last_rejection);
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
  }
  status.add("poses received", stats_.received);
  status.add("poses rejected", stats_.rejected);
  status.add("meshes published", stats_.published);
  status.add("poses skipped (no subscriber)", stats_.skipped_no_subscriber);
  status.add("mesh rate [Hz]", stats_.rateHz());
  status.add("mean latency [ms]", stats_.meanLatencyMs());
  status.add("max latency [ms]", stats_.maxLatencyMs());
  status.add("model", config_.model);
  if (predictor_) {
    status.add("GCN state restarts", state_resets_);
    status.add("GCN fallbacks to skinning", fallbacks_);
    status.add("last restart", last_reset_);
  }
  stats_.reset();
}

}  // namespace gp_ros
